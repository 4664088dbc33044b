"""Self-contained HTML rendering of a :class:`~locodrive.report.document.Report`.

Figures are embedded as base64 PNG data URIs, the style sheet is inline, nothing is fetched: the file
opens offline in any browser.  A few lines of script record, on ``<body>``, whether every figure has
decoded (``data-figures="ok"``) and any script error (``data-errors``), so that a headless browser test
can read the rendered state from the DOM.
"""

from __future__ import annotations

import base64
import html

from .document import Report, Section, Table

_STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 2em auto; max-width: 72em; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { font-size: 1.25em; border-bottom: 1px solid #999;
margin-top: 1.6em; } p.subtitle { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; } caption { caption-side: top; text-align: left; font-weight: bold; padding: 0.3em 0; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #444; } .data { font-size: 0.8em; color: #555; }
nav ol { columns: 2; font-size: 0.9em; }
"""

_CHECK = """
<script>
window.addEventListener("error", function (e) {
  document.body.dataset.errors = (document.body.dataset.errors || "") + e.message + ";";
});
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  document.body.dataset.figures = bad.length === 0 ? "ok" : "broken:" + bad.length;
  document.body.dataset.figureCount = String(imgs.length);
});
</script>
"""


def _table(t: Table) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in t.columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(v)}</td>" for v in row) + "</tr>" for row in t.rows)
    data = f'<p class="data">data: <code>{html.escape(t.data_file)}</code></p>' if t.data_file else ""
    return f"<table><caption>{html.escape(t.caption)}</caption><tr>{head}</tr>{body}</table>{data}"


def _section(number: int, s: Section) -> str:
    parts = [f'<section id="s{number}"><h2>{number}. {html.escape(s.title)}</h2>']
    parts += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
    parts += [_table(t) for t in s.tables]
    for f in s.figures:
        src = "data:image/png;base64," + base64.b64encode(f.png).decode("ascii")
        parts.append(
            f'<figure><img alt="{html.escape(f.caption)}" src="{src}">'
            f"<figcaption>{html.escape(f.caption)} (<code>{html.escape(f.name)}.svg</code>)"
            "</figcaption></figure>"
        )
    parts.append("</section>")
    return "\n".join(parts)


def render_html(report: Report) -> str:
    """The report as one HTML document (UTF-8 text)."""
    toc = "".join(
        f'<li><a href="#s{i}">{html.escape(s.title)}</a></li>' for i, s in enumerate(report.sections, 1)
    )
    body = "\n".join(_section(i, s) for i, s in enumerate(report.sections, 1))
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(report.title)}</title><style>{_STYLE}</style></head>\n<body>"
        f'<h1>{html.escape(report.title)}</h1><p class="subtitle">{html.escape(report.subtitle)}</p>'
        f"<nav><ol>{toc}</ol></nav>\n{body}\n{_CHECK}</body></html>\n"
    )
