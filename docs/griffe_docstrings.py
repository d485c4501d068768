"""A Griffe extension (``mkdocs.yml``, mkdocstrings' ``extensions``): the docstrings' reST markup as Markdown.

The docstrings are prose written with reStructuredText markup, which
mkdocstrings renders as Markdown.  ````code```` reads the same in both; this
extension turns the rest into its Markdown form before the API reference is
rendered:

- a role, ``:func:`name``` (``class``, ``mod``, ``data``, ...), becomes the
  code span it marks, ```name```; ``:class:`~a.b.C``` becomes ```C```;
- a simple table (columns framed by ``=====  =====`` lines, a continuation
  line having an empty first column) becomes a Markdown table.

Only the text shown changes; the source files are left alone.
"""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|attr|data|exc|obj|const):`~?([^`]+)`")
_BORDER = re.compile(r"^\s*=+(?: +=+)+\s*$")


def _role(match: re.Match) -> str:
    name = match.group(1)
    if match.group(0).split("`", 1)[1].startswith("~"):
        name = name.rsplit(".", 1)[-1]
    return f"``{name}``"


def _columns(border: str) -> list[int]:
    return [m.start() for m in re.finditer(r"=+", border)]


def _cells(line: str, starts: list[int]) -> list[str]:
    ends = starts[1:] + [None]
    return [line[a:b].strip() if b is not None else line[a:].strip() for a, b in zip(starts, ends)]


def _table(rows: list[list[str]], header: list[str], indent: str) -> list[str]:
    def line(cells):
        return indent + "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"
    return ["", line(header), indent + "|" + "---|" * len(header), *map(line, rows), ""]


def simple_tables_to_markdown(text: str) -> str:
    """Every reST simple table in ``text`` as a Markdown table (everything else unchanged)."""
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        # A table: border, header line, border, body lines, border.
        if (_BORDER.match(lines[i]) and i + 2 < len(lines) and _BORDER.match(lines[i + 2])
                and lines[i + 1].strip()):
            starts = _columns(lines[i])
            indent = lines[i][: starts[0]]
            header = _cells(lines[i + 1], starts)
            rows: list[list[str]] = []
            j = i + 3
            while j < len(lines) and not _BORDER.match(lines[j]):
                cells = _cells(lines[j], starts)
                if not cells[0] and rows:  # a continuation line
                    rows[-1] = [f"{old} {new}".strip() for old, new in zip(rows[-1], cells)]
                elif any(cells):
                    rows.append(cells)
                j += 1
            if j < len(lines):  # the closing border
                out.extend(_table(rows, header, indent))
                i = j + 1
                continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def to_markdown(text: str) -> str:
    return simple_tables_to_markdown(_ROLE.sub(_role, text))


class SphinxMarkup(griffe.Extension):
    """Rewrites every docstring's reST roles and simple tables as Markdown."""

    def on_object(self, *, obj, loader, **kwargs) -> None:
        if obj.docstring is not None and not obj.is_alias:
            obj.docstring.value = to_markdown(obj.docstring.value)
