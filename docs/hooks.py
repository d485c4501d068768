"""MkDocs hooks (``mkdocs.yml``, ``hooks:``): the README is the site's home, and repository files are linkable.

The pages are written to read on GitHub as well as in the site, so they link
to files outside ``docs/`` the way GitHub resolves them (``../figures/fig5.png``
from a page, ``figures/fig5.png`` and ``docs/runs.md`` from the README).  MkDocs
only knows the files under ``docs/``; these hooks

- make ``README.md`` the site's home page (``index.md``), with its links
  rewritten from the repository root to ``docs/`` (``docs/runs.md`` ->
  ``runs.md``, ``figures/fig5.png`` -> ``../figures/fig5.png``);
- render lists as GitHub does: Python-Markdown needs a blank line between a
  paragraph and the list after it, and four spaces (not two) to nest a list,
  so each page's lists are given both before they are converted (the files
  are left alone);
- add every existing repository file that a page or the README links to
  outside ``docs/`` to the site, under its own path (``figures/fig5.png``), so
  that ``mkdocs build --strict`` checks those links like any other, and a
  link to a file that does not exist still fails the build.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path
from urllib.parse import unquote

from mkdocs.structure.files import File, InclusionLevel

# A list item: "- text", "* text", "1. text".
_ITEM = re.compile(r"^( *)(?:[-*+]|\d+[.)]) ")
_FENCE = re.compile(r"^ *(?:```|~~~)")

# A Markdown inline link or image target: ](target) or ](target "title").
_LINK = re.compile(r"(\]\()([^)\s]+)")


def _root(config) -> Path:
    return Path(config.docs_dir).resolve().parent


def _relative_targets(text: str):
    for match in _LINK.finditer(text):
        target = unquote(match.group(2).split("#", 1)[0])
        if target and "://" not in target and not target.startswith(("#", "/", "mailto:")):
            yield target


def _readme_to_docs(target: str) -> str:
    """A README link (relative to the repository root) as a link from ``docs/index.md``."""
    if "://" in target or target.startswith(("#", "/", "mailto:")):
        return target
    if target.startswith("docs/"):
        return target[len("docs/"):]
    return "../" + target


def _readme_markdown(text: str) -> str:
    return _LINK.sub(lambda m: m.group(1) + _readme_to_docs(m.group(2)), text)


def _nav_paths(nav):
    """The file paths named in the ``nav`` setting."""
    if isinstance(nav, str):
        yield nav
    elif isinstance(nav, dict):
        for value in nav.values():
            yield from _nav_paths(value)
    elif isinstance(nav, list):
        for item in nav:
            yield from _nav_paths(item)


def on_files(files, config):
    root = _root(config)
    docs = Path(config.docs_dir).resolve()
    readme = root / "README.md"
    files.append(File.generated(config, "index.md", abs_src_path=str(readme), inclusion=InclusionLevel.INCLUDED))

    # Every link of every page (the README as the home page) that leaves docs/ for a file of the repository.
    pages = [(f.src_uri, Path(f.abs_src_path).read_text(encoding="utf-8"))
             for f in list(files) if f.is_documentation_page() and f.abs_src_path and f.src_uri != "index.md"]
    pages.append(("index.md", _readme_markdown(readme.read_text(encoding="utf-8"))))
    linked = [(src_uri, target) for src_uri, text in pages for target in _relative_targets(text)]
    linked += [("index.md", path) for path in _nav_paths(config.nav or [])]
    seen = {f.src_uri for f in files}
    for src_uri, target in linked:
        uri = posixpath.normpath(posixpath.join(posixpath.dirname(src_uri), target))
        if not uri.startswith("../") or uri in seen:
            continue
        path = (docs / uri).resolve()
        if not path.is_file() or root not in path.parents:
            continue  # left to MkDocs, which reports the broken link
        rel = path.relative_to(root).as_posix()
        placed = File(rel, str(root), config.site_dir, config.use_directory_urls)
        file = File(uri, str(docs), config.site_dir, config.use_directory_urls,
                    dest_uri=placed.dest_uri, inclusion=InclusionLevel.INCLUDED)
        files.append(file)
        seen.add(uri)
    return files


def github_lists(markdown: str) -> str:
    """Lists as GitHub reads them, written for Python-Markdown.

    A list right after a paragraph line gets the blank line before it that
    Python-Markdown needs; inside a list every line's indentation is doubled,
    so that GitHub's two-space (or three, after "1. ") nesting becomes the four
    that Python-Markdown nests by.  Fenced code is left as it is.
    """
    out: list[str] = []
    in_fence = in_list = False
    for line in markdown.split("\n"):
        if _FENCE.match(line):
            in_fence = not in_fence
            in_list = in_list and bool(line[: len(line) - len(line.lstrip())])
            out.append(line)
            continue
        if in_fence:
            out.append(line)
            continue
        stripped = line.lstrip(" ")
        indent = len(line) - len(stripped)
        if _ITEM.match(line) and (in_list or indent == 0):
            if not in_list and out and out[-1].strip() and not out[-1].lstrip().startswith(("#", "|")):
                out.append("")
            in_list = True
            out.append(" " * (2 * indent) + stripped)
        elif in_list and stripped and indent == 0 and out and not out[-1].strip():
            in_list = False  # a paragraph after the list's blank line
            out.append(line)
        elif in_list and stripped.startswith(("#", "|")) and indent == 0:
            in_list = False
            out.append(line)
        elif in_list and stripped:
            out.append(" " * (2 * indent) + stripped)  # a continuation line of an item
        else:
            out.append(line)
    return "\n".join(out)


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri == "index.md" and page.file.generated_by is not None:
        markdown = _readme_markdown(markdown)
    return github_lists(markdown)

