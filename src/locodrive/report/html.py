"""Self-contained HTML rendering of a :class:`~locodrive.report.document.Report`.

The summary comes first (``<section id="summary">``), then the table of contents and the numbered
sections.  Static figures are embedded as base64 PNG data URIs; figures with an interactive version are
drawn by plotly.js, which is embedded inline once (from the ``plotly`` package), their data in
``<script type="application/json">`` blocks.  The style sheet is inline, nothing is fetched: the file
opens offline in any browser.  A few lines of script record, on ``<body>``, whether every static figure
has decoded and every interactive one has been drawn (``data-figures="ok"``, ``data-figure-count``,
``data-interactive``) and any script error (``data-errors``), so that a headless browser test can read
the rendered state from the DOM.
"""

from __future__ import annotations

import base64
import html
import json

from .document import Figure, Report, Section, Table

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
#summary { border: 2px solid #446; border-radius: 6px; padding: 0.4em 1.2em 0.8em; background: #f7f8fc; }
#summary h2 { margin-top: 0.4em; } #summary p:first-of-type { font-weight: bold; font-size: 1.05em; }
p.damping { font-size: 0.85em; color: #335; font-style: italic; }
div.plot { width: 100%; height: 520px; border: 1px solid #ddd; }
"""

_CHECK = """
<script>
window.addEventListener("error", function (e) {
  document.body.dataset.errors = (document.body.dataset.errors || "") + e.message + ";";
});
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var plots = Array.prototype.slice.call(document.querySelectorAll("div.plot"));
  var drawn = function () {
    return plots.filter(function (d) { return d.classList.contains("js-plotly-plot"); }).length;
  };
  var jobs = plots.map(function (div) {
    var spec = JSON.parse(document.getElementById(div.id + "-data").textContent);
    if (typeof Plotly === "undefined") { return Promise.reject(new Error("plotly.js missing")); }
    return Plotly.newPlot(div, {data: spec.data, layout: spec.layout, frames: spec.frames || [],
                                config: {responsive: true, displaylogo: false}});
  });
  Promise.all(jobs).then(function () {
    document.body.dataset.interactive = "drawn:" + drawn() + "/" + plots.length;
  }, function (e) {
    document.body.dataset.errors = (document.body.dataset.errors || "") + e.message + ";";
  }).then(function () {
    var ok = bad.length === 0 && drawn() === plots.length;
    document.body.dataset.figures = ok ? "ok" : "broken:" + (bad.length + plots.length - drawn());
    document.body.dataset.figureCount = String(imgs.length + plots.length);
    var summary = document.getElementById("summary");
    if (summary) {
      var r = summary.getBoundingClientRect();
      document.body.dataset.summaryBox = [r.left, r.top + window.scrollY, r.width, r.height]
        .map(function (v) { return v.toFixed(0); }).join(",");
      document.body.dataset.summaryRows = String(summary.querySelectorAll("table.verdicts tr").length - 1);
    }
  });
});
</script>
"""


def _plotly() -> str:
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _json_script(element_id: str, data: dict) -> str:
    text = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}">{text}</script>'


def _figure(f: Figure) -> str:
    caption = f"<figcaption>{html.escape(f.caption)} (<code>{html.escape(f.name)}.svg</code>)</figcaption>"
    if f.interactive is not None:
        div = f"fig-{f.name}"
        return (
            f'<figure><div class="plot" id="{div}" role="img" aria-label="{html.escape(f.caption)}"></div>'
            f"{_json_script(div + '-data', f.interactive)}{caption}</figure>"
        )
    src = "data:image/png;base64," + base64.b64encode(f.png).decode("ascii")
    return f'<figure><img alt="{html.escape(f.caption)}" src="{src}">{caption}</figure>'


def _table(t: Table) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in t.columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(v)}</td>" for v in row) + "</tr>" for row in t.rows)
    data = f'<p class="data">data: <code>{html.escape(t.data_file)}</code></p>' if t.data_file else ""
    kind = f' class="{html.escape(t.kind)}"' if t.kind else ""
    return f"<table{kind}><caption>{html.escape(t.caption)}</caption><tr>{head}</tr>{body}</table>{data}"


def _section(key: str, heading: str, s: Section) -> str:
    parts = [f'<section id="{key}"><h2>{html.escape(heading)}</h2>']
    if s.damping:
        parts.append(f'<p class="damping">Damping: {html.escape(s.damping)}.</p>')
    parts += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
    parts += [_table(t) for t in s.tables]
    parts += [_figure(f) for f in s.figures]
    parts.append("</section>")
    return "\n".join(parts)


def render_html(report: Report) -> str:
    """The report as one HTML document (UTF-8 text)."""
    toc = "".join(
        f'<li><a href="#s{i}">{html.escape(s.title)}</a></li>' for i, s in enumerate(report.sections, 1)
    )
    body = "\n".join(_section(f"s{i}", f"{i}. {s.title}", s) for i, s in enumerate(report.sections, 1))
    summary = _section("summary", report.summary.title, report.summary) if report.summary else ""
    interactive = any(f.interactive is not None for s in report.sections for f in s.figures)
    library = f"<script>{_plotly()}</script>\n" if interactive else ""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(report.title)}</title><style>{_STYLE}</style></head>\n<body>"
        f'<h1>{html.escape(report.title)}</h1><p class="subtitle">{html.escape(report.subtitle)}</p>'
        f"{summary}\n<nav><ol>{toc}</ol></nav>\n{body}\n{library}{_CHECK}</body></html>\n"
    )
