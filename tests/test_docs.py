"""The user's guide: the site builds without a warning, and the README stays a short front page.

``mkdocs build --strict`` fails on any broken link between the pages (and from
them to the repository's files), any page missing from the nav's targets, and
any docstring the API reference cannot render.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The README's two set-up commands: .ci/run and the CI depend on them, word for word.
SETUP = (
    "python3.11 -m venv .venv && . .venv/bin/activate && pip install -e . && snakemake --cores 2",
    'python3.11 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" && pytest',
)


def test_site_builds_strict(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert result.returncode == 0, f"mkdocs build --strict failed:\n{result.stdout}\n{result.stderr}"
    site = tmp_path / "site"
    assert (site / "index.html").is_file()  # the README, as the home page
    assert (site / "api" / "index.html").is_file()
    assert (site / "figures" / "fig5.png").is_file()  # the README's figure, linked from outside docs/
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    assert "check_every_job" in api and "InteractiveLoop" in api
    assert ":func:" not in api and ":class:" not in api  # reST roles shown as code (docs/griffe_docstrings.py)


def readme_lines() -> list[str]:
    return (ROOT / "README.md").read_text(encoding="utf-8").splitlines()


def test_readme_is_a_short_front_page():
    assert len(readme_lines()) < 200


def test_readme_starts_with_the_setup_commands():
    lines = readme_lines()
    assert lines[0].startswith("# ")
    i = 1
    while not lines[i].strip():  # the blank line after the title
        i += 1
    while lines[i].strip():  # the first paragraph
        i += 1
    while not lines[i].strip():
        i += 1
    assert lines[i : i + 4] == ["```bash", *SETUP, "```"]
    # .ci/run runs the second command as it is written in the README.
    assert SETUP[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_readme_links_exist():
    """Every relative link of the README (GitHub resolves them from the root) names a file that exists."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = [t.split("#", 1)[0] for t in re.findall(r"\]\(([^)\s]+)", text)]
    relative = [t for t in targets if t and "://" not in t and not t.startswith(("#", "mailto:"))]
    assert relative
    missing = [t for t in relative if not (ROOT / t).exists()]
    assert not missing, f"README links to missing files: {missing}"


def test_readme_links_every_docs_page():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    pages = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").rglob("*.md"))
    unlinked = [page for page in pages if f"]({page}" not in text]
    assert not unlinked, f"README does not link these docs pages: {unlinked}"


def test_no_file_points_at_shared():
    """No documentation page points at ../shared/ (a folder users never see)."""
    pages = [ROOT / "README.md", ROOT / "mkdocs.yml", ROOT / "CITATION.cff", *sorted((ROOT / "docs").rglob("*.md"))]
    offenders = [str(p.relative_to(ROOT)) for p in pages
                 if re.search(r"\.\./shared\b|/work/shared", p.read_text(encoding="utf-8"))]
    assert not offenders, offenders


def test_readme_lists_every_registered_figure_and_table():
    from steerbench.plots.registry import TARGETS

    readme = (ROOT / "README.md").read_text()
    assert [name for name in TARGETS if f"| `{name}` |" not in readme] == []
