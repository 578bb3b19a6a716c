"""The reproduction report as one HTML page (``reproduction_report.html``), opened offline.

:func:`render` turns the rows that :mod:`sleigh_mj.report.figures` writes into
``reproduction_report.md`` into a single page: the verdict counts at the top (an
``inconclusive at quick resolution`` count set apart from the decided ones), then one
section per script with its figures beside a table of its claims, each row with its
verdict coloured, its parameters and initial conditions, the commands that redo and
check it, and links to the script's ``.npz`` results (and, with ``--scrutiny``, the
three scrutiny columns and the claims' JSON). Checkboxes and a text box filter the rows
(a few lines of inline script; the table is complete without it); a link can carry a
filter, ``reproduction_report.html#hide=reproduced,differs&q=fig11``.

The page is self-contained: the style and script are inline, the figures and results
are linked relative to the page (they lie beside it in the output folder), and nothing
is fetched from a network. No plotting, no GL: only the standard library.
"""

from __future__ import annotations

import html
import urllib.parse

from .figkit import INCONCLUSIVE

__all__ = ["render", "VERDICT_CLASS"]

#: CSS class of each verdict (the colours in :data:`_STYLE`).
VERDICT_CLASS = {
    "reproduced": "v-ok",
    "differs": "v-differs",
    "not reproduced": "v-not",
    INCONCLUSIVE: "v-inconclusive",
}

_STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #1f2328; }
h1 { font-size: 1.6em; margin: 0 0 .3em; }
h2 { font-size: 1.2em; margin: 0 0 .4em; }
ul.meta { margin: .3em 0 1em; padding-left: 1.2em; }
code { font: 12px ui-monospace, monospace; background: #f3f4f6; padding: 0 .2em; }
.counts { display: flex; flex-wrap: wrap; gap: .5em; align-items: center; margin: .6em 0; }
.counts .apart { margin-left: 1.5em; padding-left: 1.5em; border-left: 2px solid #d0d7de; }
.count { display: inline-flex; gap: .4em; align-items: center; padding: .3em .7em;
  border-radius: 1em; font-weight: 600; cursor: pointer; }
.count .n { font-size: 1.3em; }
.filter { margin: .4em 0 1.2em; }
.filter input[type=search] { width: 24em; padding: .2em .4em; }
section.figure { display: grid; grid-template-columns: minmax(260px, 34%) 1fr; gap: 1em;
  border-top: 1px solid #d0d7de; padding: 1em 0; }
section.figure.empty { display: none; }
.images img { max-width: 100%; border: 1px solid #d0d7de; margin-bottom: .4em; }
.files { font-size: 12px; }
table { border-collapse: collapse; width: 100%; }
th, td { border: 1px solid #d0d7de; padding: .3em .4em; vertical-align: top; text-align: left; }
th { background: #f6f8fa; font-size: 12px; }
td.params { font-size: 12px; min-width: 16em; max-width: 26em; overflow-wrap: anywhere; }
tr.claim.hidden { display: none; }
.verdict { font-weight: 600; white-space: nowrap; padding: .1em .4em; border-radius: .3em; }
.reason { font-size: 12px; margin-top: .3em; }
.v-ok { background: #dafbe1; color: #116329; }
.v-differs { background: #fff1c2; color: #7a4a00; }
.v-not { background: #ffdcd7; color: #a40e26; }
.v-inconclusive { background: #eaeef2; color: #424a53; border: 1px dashed #8c959f; }
"""

_SCRIPT = """
(function () {
  var boxes = document.querySelectorAll('.count input');
  var text = document.getElementById('filter-text');
  var shown = document.getElementById('shown');
  function apply() {
    var on = {};
    boxes.forEach(function (b) { on[b.value] = b.checked; });
    var words = text.value.toLowerCase();
    var n = 0;
    document.querySelectorAll('section.figure').forEach(function (sec) {
      var rows = sec.querySelectorAll('tr.claim');
      var visible = 0;
      rows.forEach(function (tr) {
        var ok = on[tr.dataset.verdict] !== false &&
          (!words || tr.textContent.toLowerCase().indexOf(words) >= 0);
        tr.classList.toggle('hidden', !ok);
        if (ok) { visible += 1; }
      });
      n += visible;
      sec.classList.toggle('empty', rows.length > 0 && visible === 0);
    });
    shown.textContent = String(n);
  }
  // a link can carry a filter: #hide=VERDICT,VERDICT&q=TEXT
  var args = new URLSearchParams(window.location.hash.slice(1));
  var hide = (args.get('hide') || '').split(',');
  boxes.forEach(function (b) {
    if (hide.indexOf(b.value) >= 0) { b.checked = false; }
    b.addEventListener('change', apply);
  });
  text.value = args.get('q') || '';
  text.addEventListener('input', apply);
  apply();
})();
"""


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _href(rel: str) -> str:
    """A relative link (forward slashes, each segment quoted); never an absolute URL."""
    if "://" in rel or rel.startswith(("/", "\\")):
        raise ValueError(f"links of the report must be relative to it, got {rel!r}")
    return "/".join(urllib.parse.quote(part) for part in rel.replace("\\", "/").split("/"))


def _verdict_cell(row) -> str:
    v = row["verdict"]
    out = f'<span class="verdict {VERDICT_CLASS[v]}">{_e(v)}</span>'
    if row.get("reason"):
        out += (
            f'<div class="reason">{_e(row["reason"])} (the quick numbers alone: '
            f"{_e(row.get('quick_verdict') or '-')})</div>"
        )
    return out


def _badge(verdict: str, k: int) -> str:
    return (
        f'<label class="count {VERDICT_CLASS[verdict]}" title="show or hide these rows">'
        f'<input type="checkbox" value="{_e(verdict)}" checked>'
        f'<span class="n">{k}</span> {_e(verdict)}</label>'
    )


def _counts_html(counts, inconclusive: int) -> str:
    """The counts at the top, each a filter: the decided, then the inconclusive apart."""
    out = '<div class="counts" id="counts">' + "".join(_badge(v, k) for v, k in counts.items())
    if inconclusive:
        out += (
            '<span class="apart">not counted among the decided: '
            + _badge(INCONCLUSIVE, inconclusive)
            + "</span>"
        )
    return out + "</div>"


def _row_html(r, commands, links, scrutiny_cells) -> str:
    """One claim's table row (``data-verdict`` for the filter)."""
    params = _e(r["conditions"])
    for j, c in enumerate(commands):
        params += f"<br>{'redo' if j == 0 else 'check'}: <code>{_e(c)}</code>"
    for f in links:
        params += f'<br><a href="{_href(f)}">{_e(f)}</a>'
    cells = [_e(r["claim"]), _e(r["paper"]), _e(r["computed"]), _e(r["fullbody"] or "-")]
    tds = "".join(f"<td>{c}</td>" for c in cells)
    tds += f"<td>{_verdict_cell(r)}</td>" + f'<td class="params">{params}</td>'
    if scrutiny_cells is not None:
        tds += "".join(f"<td>{_e(c)}</td>" for c in scrutiny_cells)
    return f'<tr class="claim" data-verdict="{_e(r["verdict"])}">{tds}</tr>'


def _section_html(sec, head, trs) -> list[str]:
    """A script's section: its figures and results on the left, its claims' table beside."""
    out = [f'<section class="figure" id="{_e(sec["name"])}">', '<div class="images">']
    out.append(f"<h2>{_e(sec['name'])}</h2>")
    for img in sec["images"]:
        h = _href(img)
        out.append(f'<a href="{h}"><img src="{h}" alt="{_e(img)}" loading="lazy"></a>')
    if sec["results"]:
        out.append(
            '<div class="files">results: '
            + ", ".join(f'<a href="{_href(f)}">{_e(f)}</a>' for f in sec["results"])
            + "</div>"
        )
    out += ["</div>", "<div>"]
    if trs:
        out.append('<table class="verdicts">')
        out.append("<tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>")
        out += trs
        out.append("</table>")
    else:
        out.append("<p>No report rows: a figure only.</p>")
    out += ["</div>", "</section>"]
    return out


def render(
    rows,
    *,
    title: str,
    lines,
    sections,
    counts,
    inconclusive: int,
    scrutiny_cells=None,
    commands=None,
    links=None,
) -> str:
    """The page's HTML text.

    Parameters
    ----------
    rows : list of dict
        The report's rows (:func:`sleigh_mj.report.figkit.row`), in the Markdown report's order.
    title : str
        The page's heading.
    lines : list of str
        The report's header lines, as plain text (made, command, resolution, times).
    sections : list of dict
        One per script run, in order: ``name``, ``images`` and ``results`` (paths
        relative to the page). A row appears in the section whose ``name`` is its
        ``figure``.
    counts : dict
        Decided verdict -> number of rows (the top of the page, in this order).
    inconclusive : int
        Rows inconclusive at quick resolution, counted apart.
    scrutiny_cells : list of list of str, optional
        Per row, the robustness, fragile and where-it-holds cells (``figures
        --scrutiny``); None: no such columns.
    commands, links : list of list of str, optional
        Per row, the commands that redo it (the first) and check it (the others), and
        further relative links (the claims' scrutiny results).

    Returns
    -------
    str
        The whole document.

    Raises
    ------
    ValueError
        A row's figure not among ``sections``, a link not relative, or a per-row list
        of another length than ``rows``.
    """
    n = len(rows)
    for name, per in (("scrutiny_cells", scrutiny_cells), ("commands", commands), ("links", links)):
        if per is not None and len(per) != n:
            raise ValueError(f"{name} must have one entry per row ({n}), got {len(per)}")
    names = [s["name"] for s in sections]
    for r in rows:
        if r["figure"] not in names:
            raise ValueError(f"row of {r['figure']!r} has no section (sections: {names})")
    out = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(title)}</title>",
        f"<style>{_STYLE}</style>",
        "</head>",
        "<body>",
        f"<h1>{_e(title)}</h1>",
        '<ul class="meta">' + "".join(f"<li>{_e(x)}</li>" for x in lines) + "</ul>",
        _counts_html(counts, inconclusive),
        '<div class="filter"><input type="search" id="filter-text" '
        'placeholder="filter rows by any text" aria-label="filter rows">'
        f' showing <span id="shown">{n}</span> of {n} rows</div>',
    ]
    head = ["claim", "paper", "computed (reduced model)", "full body (MuJoCo)", "verdict"]
    head += ["parameters, initial conditions; commands"]
    if scrutiny_cells is not None:
        head += ["robustness", "fragile", "where a failing claim holds"]
    for sec in sections:
        trs = [
            _row_html(
                r,
                commands[i] if commands else [],
                links[i] if links else [],
                scrutiny_cells[i] if scrutiny_cells is not None else None,
            )
            for i, r in enumerate(rows)
            if r["figure"] == sec["name"]
        ]
        out += _section_html(sec, head, trs)
    out += [f"<script>{_SCRIPT}</script>", "</body>", "</html>", ""]
    return "\n".join(out)
