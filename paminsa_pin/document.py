"""A small document model for the report — headings, paragraphs, tables, figures, an embedded
page — rendered once as Markdown and once as a self-contained HTML page (PNG figures inlined as
base64 data URIs; an embedded page is referenced by its relative path).

Text may use three inline marks, the same in both outputs: ```code```, ``**bold**`` and
``[text](relative/link)``.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeAlias


@dataclass(frozen=True)
class Heading:
    """A section heading: ``text`` at ``level`` (2 = section, 3 = subsection; 1 is the title)."""

    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of text (inline marks allowed)."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table; ``caption`` says what it shows (numbered "Table n." in both outputs)."""

    header: tuple[str, ...]
    rows: list[tuple[str, ...]]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """A PNG of the report folder (``file``, relative) with its caption (numbered "Figure n.")."""

    file: str
    caption: str
    alt: str = ""


@dataclass(frozen=True)
class Page:
    """Another HTML page of the report folder, embedded (iframe) in the HTML, linked in Markdown."""

    file: str
    caption: str
    height_px: int = 480


#: one block of a :class:`Document`
Block: TypeAlias = Heading | Paragraph | Table | Figure | Page


@dataclass
class Document:
    """A titled list of blocks (:class:`Heading`, :class:`Paragraph`, :class:`Table`,
    :class:`Figure`, :class:`Page`), in reading order."""

    title: str
    blocks: list[Block] = field(default_factory=list)

    def add(self, *blocks: Block) -> None:
        """Append blocks at the end."""
        self.blocks.extend(blocks)


_INLINE = re.compile(r"`([^`]+)`|\*\*([^*]+)\*\*|\[([^\]]+)\]\(([^)\s]+)\)")


def _inline_html(text: str) -> str:
    out, pos = [], 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        code, bold, label, href = m.groups()
        if code is not None:
            out.append(f"<code>{html.escape(code)}</code>")
        elif bold is not None:
            out.append(f"<strong>{html.escape(bold)}</strong>")
        else:
            out.append(f'<a href="{html.escape(href)}">{html.escape(label)}</a>')
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def _numbered(blocks):
    """Yield (block, number): tables and figures are numbered separately, in order."""
    count = {Table: 0, Figure: 0}
    for b in blocks:
        if type(b) in count:
            count[type(b)] += 1
            yield b, count[type(b)]
        else:
            yield b, None


def _cell(text: str) -> str:
    """A Markdown table cell: a literal ``|`` (as in |τ|) escaped."""
    return text.replace("|", "\\|")


def to_markdown(doc: Document) -> str:
    """The document as GitHub-flavoured Markdown (figures and pages referenced by relative path)."""
    lines = [f"# {doc.title}", ""]
    for b, n in _numbered(doc.blocks):
        if isinstance(b, Heading):
            lines += ["#" * b.level + " " + b.text, ""]
        elif isinstance(b, Paragraph):
            lines += [b.text, ""]
        elif isinstance(b, Table):
            if b.caption:
                lines += [f"*Table {n}. {b.caption}*", ""]
            lines.append("| " + " | ".join(_cell(h) for h in b.header) + " |")
            lines.append("|" + "---|" * len(b.header))
            lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in b.rows]
            lines.append("")
        elif isinstance(b, Figure):
            lines += [f"![{b.alt or b.file}]({b.file})", "", f"*Figure {n}. {b.caption}*", ""]
        elif isinstance(b, Page):
            lines += [f"[{b.file}]({b.file}): {b.caption}", ""]
    return "\n".join(lines)


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.92em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
caption { caption-side: top; text-align: left; font-style: italic; padding-bottom: 0.3em; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-style: italic; margin-top: 0.3em; }
iframe { width: 100%; border: 1px solid #ddd; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def to_html(doc: Document, folder: str | Path) -> str:
    """The document as one HTML page; the PNGs of ``folder`` are inlined as data URIs, so the
    page opens offline and alone (a :class:`Page` is referenced by its relative path)."""
    folder = Path(folder)
    parts = [
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(doc.title)}</title>", f"<style>{_STYLE}</style>", "</head>", "<body>",
        f"<h1>{html.escape(doc.title)}</h1>",
    ]  # fmt: skip
    for b, n in _numbered(doc.blocks):
        if isinstance(b, Heading):
            parts.append(f"<h{b.level}>{_inline_html(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            parts.append(f"<p>{_inline_html(b.text)}</p>")
        elif isinstance(b, Table):
            parts.append("<table>")
            if b.caption:
                parts.append(f"<caption>Table {n}. {_inline_html(b.caption)}</caption>")
            parts.append("<tr>" + "".join(f"<th>{_inline_html(h)}</th>" for h in b.header) + "</tr>")
            parts += ["<tr>" + "".join(f"<td>{_inline_html(c)}</td>" for c in row) + "</tr>"
                      for row in b.rows]
            parts.append("</table>")
        elif isinstance(b, Figure):
            data = base64.b64encode((folder / b.file).read_bytes()).decode("ascii")
            parts.append(
                f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(b.alt or b.file)}">'
                f"<figcaption>Figure {n}. {_inline_html(b.caption)}</figcaption></figure>"
            )
        elif isinstance(b, Page):
            href = html.escape(b.file)
            parts.append(
                f'<figure><iframe src="{href}" height="{b.height_px}" title="{href}"></iframe>'
                f'<figcaption>{_inline_html(b.caption)} (<a href="{href}">open {href} alone</a>)</figcaption>'
                "</figure>"
            )
    parts += ["</body>", "</html>"]
    return "\n".join(parts) + "\n"
