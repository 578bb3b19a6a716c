"""The HTML reproduction report: written beside the Markdown from the same rows, opened in
headless Chromium (a screenshot that is not blank, as many table rows as the Markdown, no
console errors, the inline filter working), no network fetches, and the verdict
``inconclusive at quick resolution`` with its reason, counted apart from the decided ones.

The page is built from a small synthetic report through the runner's own writer
(:func:`sleigh_mj.report.figures.write_reports`), so the browser test takes seconds; the quick
run's page is checked in ``test_figures.py``. The browser test skips, with the reason,
only where Debian's ``chromium`` is not installed (``.ci/run`` installs it, and fails if
the test skips there).
"""

import html
import os
import re
import subprocess

import numpy as np
import pytest
from conftest import needs_system

from sleigh_mj import figkit, figures


def _rows():
    r = figkit.row
    v = figkit.verdict
    return [
        r("fig02", "eq 18 agrees with eq 12", "p(tau)", "1.2% apart", v(True), conditions="fig2"),
        r("fig02", "the level is eq 22's", "0.2477", "0.2452", v(False, differs=True),
          conditions="fig2, 1000 periods", fullbody="0.2450"),
        r("fig05", "s = 0.0011: chaotic", "chaotic", "L1 -0.16", v(False, differs=True),
          conditions="fig5b, 600 periods", inconclusive="600 periods: still in transit"),
        r("fig05", "bounded <growth> & 'quotes'", "bounded", "max|p| = 3", v(False),
          conditions="fig5c | s = 0.01"),
        r("realizations", "damper: order 1", "order 1", "reference", v(None, differs=True),
          fullbody="order nan over 1 points", conditions="k:10:1000:3",
          inconclusive="one sweep point above MuJoCo's floor: no slope to fit"),
    ]  # fmt: skip


@pytest.fixture
def report(tmp_path):
    """A small report through the runner's writer: two figures and their results beside it."""
    plt = figkit.style()
    for name in ("fig02", "fig05", "fig05b_extra"):
        fig, ax = plt.subplots(figsize=(3, 2))
        ax.plot([0, 1, 2], [0, 1, 0.5])
        figkit.save(fig, str(tmp_path), name)
    np.savez(tmp_path / "fig05.npz", p=np.arange(3.0))
    rows = _rows()
    md, page = figures.write_reports(
        str(tmp_path),
        rows,
        {"fig02": 1.0, "fig05": 2.0, "realizations": 3.0},
        scripts=["fig02", "fig05", "realizations"],
        quick=True,
        command="sleigh-mj figures --quick --out-dir x",
    )
    return tmp_path, rows, md, page


def _md_table(md):
    return [ln for ln in open(md).read().splitlines() if re.match(r"^\| (fig\d\d|realiz)", ln)]


def test_the_page_and_the_markdown_have_the_same_rows_and_counts(report):
    out, rows, md, page = report
    text = open(page).read()
    assert len(_md_table(md)) == len(rows) == text.count('<tr class="claim"') == 5
    # the counts at the top: the decided ones, then the inconclusive apart with its number
    counts = re.findall(r'<span class="n">(\d+)</span> ([a-z ]+)</label>', text)
    assert counts == [
        ("1", "reproduced"),
        ("1", "differs"),
        ("1", "not reproduced"),
        ("2", figkit.INCONCLUSIVE),
    ]
    apart = re.search(r'<span class="apart">(.*?)</label></span>', text).group(1)
    assert f'<span class="n">2</span> {figkit.INCONCLUSIVE}' in apart and "v-inconclusive" in apart
    # each row: its verdict as data and as a coloured badge, its parameters, its commands
    for r in rows:
        assert f'data-verdict="{r["verdict"]}"' in text
        assert html.escape(r["conditions"]) in text
    assert text.count('class="verdict v-inconclusive"') == 2
    assert "redo: <code>sleigh-mj figures --only fig05 --quick --out-dir" in text
    # characters that HTML or Markdown would misread are escaped
    assert "bounded &lt;growth&gt; &amp; &#x27;quotes&#x27;" in text
    assert "fig5c \\| s = 0.01" in open(md).read()
    # the figures beside their claims (fig05's extra PNG too) and the .npz results linked
    assert re.search(r'id="fig05">.*src="fig05.png".*src="fig05b_extra.png"', text, re.S)
    assert '<a href="fig05.npz">fig05.npz</a>' in text
    assert "No report rows" not in text  # realizations has rows, only no PNG here


def test_no_network_fetches_and_every_link_resolves(report):
    out, _, _, page = report
    text = open(page).read()
    low = text.lower()
    for bad in ('src="http', 'href="http', "src='http", 'src="//', 'href="//', "url(", "@import"):
        assert bad not in low, bad
    assert "<link" not in low and "<script src" not in low  # style and script are inline
    targets = re.findall(r'(?:src|href)="([^"]+)"', text)
    assert targets and all(not re.match(r"[a-z]+:", t) for t in targets), targets
    for t in targets:
        assert (out / t).is_file(), t


def test_inconclusive_rows_keep_their_reason_and_are_counted_apart(report):
    out, rows, md, page = report
    lines = open(md).read().splitlines()
    verdicts = next(ln for ln in lines if ln.startswith("- verdicts:"))
    assert verdicts == (
        "- verdicts: reproduced: 1, differs: 1, not reproduced: 1 (3 of 5 rows decided)"
    )
    apart = next(ln for ln in lines if ln.startswith(f"- {figkit.INCONCLUSIVE}:"))
    assert apart.startswith(f"- {figkit.INCONCLUSIVE}: 2, not counted above")
    for r in rows:
        if r["verdict"] == figkit.INCONCLUSIVE:
            assert r["reason"] and r["reason"] in apart
            cell = f"**{figkit.INCONCLUSIVE}**: {r['reason']} (the quick numbers alone: differs)"
            assert any(cell in ln for ln in _md_table(md)), cell
        else:
            assert r["reason"] == r["quick_verdict"] == ""
    assert rows[2]["quick_verdict"] == rows[4]["quick_verdict"] == "differs"


def test_row_refuses_an_undecided_verdict_without_its_reason():
    with pytest.raises(ValueError, match="inconclusive=REASON"):
        figkit.row("fig02", "c", "p", "c", figkit.INCONCLUSIVE)
    with pytest.raises(ValueError, match="verdict must be one of"):
        figkit.row("fig02", "c", "p", "c", "maybe")
    with pytest.raises(ValueError, match="inconclusive must be the reason"):
        figkit.row("fig02", "c", "p", "c", "differs", inconclusive=True)
    # blank reasons decide: the verdict stays
    assert figkit.row("fig02", "c", "p", "c", "differs", inconclusive="  ")["verdict"] == "differs"
    assert figkit.VERDICTS == ("reproduced", "differs", "not reproduced", figkit.INCONCLUSIVE)


def test_the_page_refuses_a_row_without_a_section_and_absolute_links(tmp_path):
    from sleigh_mj.report import html as report_html

    rows = _rows()[:1]
    kw = dict(title="t", lines=[], counts={"reproduced": 1}, inconclusive=0)
    with pytest.raises(ValueError, match="has no section"):
        report_html.render(rows, sections=[{"name": "fig05", "images": [], "results": []}], **kw)
    sec = [{"name": "fig02", "images": ["https://example.org/x.png"], "results": []}]
    with pytest.raises(ValueError, match="relative"):
        report_html.render(rows, sections=sec, **kw)
    sec = [{"name": "fig02", "images": [], "results": []}]
    with pytest.raises(ValueError, match="one entry per row"):
        report_html.render(rows, sections=sec, commands=[], **kw)


def _chromium():
    return needs_system("chromium")  # Debian's chromium (.ci/run installs it)


def _browse(browser, tmp_path, url, *extra):
    """Run headless Chromium on ``url``; returns (stdout, the console lines of its log)."""
    cmd = [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        "--no-first-run",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--enable-logging=stderr",
        "--v=0",
        # any fetch beyond the page's folder would fail, and say so in the log
        "--host-resolver-rules=MAP * ~NOTFOUND",
        *extra,
        url,
    ]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=90)
    assert res.returncode == 0, res.stderr[-2000:]
    console = [
        ln
        for ln in res.stderr.splitlines()
        if "CONSOLE" in ln or "Uncaught" in ln or "ERR_NAME_NOT_RESOLVED" in ln
    ]
    return res.stdout, console


@pytest.mark.validation  # Chromium's start alone is 5-9 s, near the default tier's cap
def test_the_page_renders_in_headless_chromium(report, tmp_path):
    browser = _chromium()
    out, rows, md, page = report
    url = "file://" + os.path.abspath(page)
    shot = tmp_path / "shot.png"
    _, console = _browse(browser, tmp_path, url, f"--screenshot={shot}", "--window-size=1280,900")
    assert console == [], console
    import matplotlib.image

    img = matplotlib.image.imread(str(shot))[..., :3]
    assert img.shape[:2] == (900, 1280)
    # not blank: 3 % of the pixels or more are not white (8 % measured), and the text and figures
    # give more than a few hundred distinct colours
    assert (img.min(axis=2) < 0.9).mean() > 0.03
    assert len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 300
    # the verdict badges are coloured: the reproduced green and the not-reproduced red fill
    for hex_ in ("dafbe1", "ffdcd7"):
        rgb = np.array([int(hex_[i : i + 2], 16) for i in (0, 2, 4)]) / 255
        assert (np.abs(img - rgb).max(axis=2) < 2.5 / 255).sum() > 200, hex_
    # after the page's script ran: every row of the Markdown is a row of the table, and
    # the filter from the link hides the reproduced and inconclusive ones
    dom, console = _browse(browser, tmp_path, url, "--dump-dom")
    assert console == [], console
    n = len(_md_table(md))
    assert len(re.findall(r'<tr class="claim"', dom)) == n == len(rows)
    assert re.search(rf'id="shown">{n}<', dom)
    hide = "#hide=reproduced," + figkit.INCONCLUSIVE.replace(" ", "%20")
    dom, console = _browse(browser, tmp_path, url + hide, "--dump-dom")
    assert console == [], console
    hidden = len(re.findall(r'<tr class="claim hidden"', dom))
    assert hidden == 3 and re.search(rf'id="shown">{n - 3}<', dom)
    assert '<section class="figure" id="realizations">' not in dom  # all its rows hidden
    assert '<section class="figure empty" id="realizations">' in dom


def test_a_backtick_in_the_command_stays_inside_its_code_span(tmp_path):
    # an --out-dir with a backtick: the Markdown's code span is fenced longer than any run
    # of backticks in it, so no part is read as Markdown or live HTML; the page shows the
    # command as it was, escaped
    cmd = "sleigh-mj figures --out-dir 'a`<img src=x onerror=alert(1)>`b'"
    rows = [r for r in _rows() if r["figure"] == "fig02"]
    md, page = figures.write_reports(
        str(tmp_path), rows, {}, scripts=["fig02"], quick=True, command=cmd
    )
    line = next(x for x in open(md).read().splitlines() if x.startswith("- command:"))
    assert line == f"- command: ``{cmd}``"
    assert figures._md_code("`x`") == "`` `x` ``" and figures._md_code("a``b") == "```a``b```"
    html = open(page).read()
    assert "<img src=x" not in html and "&lt;img src=x onerror=alert(1)&gt;" in html
    assert "a`&lt;img" in html  # the backtick kept, not stripped


def test_the_page_shows_only_the_files_of_this_run(tmp_path):
    import os
    import time

    plt = figkit.style()
    for name in ("fig02", "fig02_old"):
        fig, ax = plt.subplots(figsize=(3, 2))
        ax.plot([0, 1], [0, 1])
        figkit.save(fig, str(tmp_path), name)
    old = time.time() - 3600
    os.utime(tmp_path / "fig02_old.png", (old, old))  # a stray file of an earlier day
    md, page = figures.write_reports(
        str(tmp_path),
        [r for r in _rows() if r["figure"] == "fig02"],
        {},
        scripts=["fig02"],
        quick=True,
        command="x",
        since=time.time() - 60,
    )
    html = open(page).read()
    assert "fig02.png" in html and "fig02_old.png" not in html
