"""The paper's figures in --quick mode: all twelve PNGs, the report, and its numbers."""

import json
import os
import re

import numpy as np
import pytest

from sleigh_mj import figkit
from sleigh_mj.cli import main
from sleigh_mj.report.figures import FIGURES


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    from sleigh_mj import figures

    res = figures.run_figures(str(out), quick=True, workers=2, command="test")
    return out, res


def _row(res, figure, start):
    rows = [r for r in res["rows"] if r["figure"] == figure and r["claim"].startswith(start)]
    assert rows, (figure, start)
    return rows[0]


@pytest.mark.validation
def test_all_twelve_pngs_and_the_report(quick_run):
    out, res = quick_run
    for name in FIGURES:
        png = out / f"{name}.png"
        assert png.exists() and png.stat().st_size > 10000, name
    rep = (out / "reproduction_report.md").read_text()
    table = [ln for ln in rep.splitlines() if re.match(r"^\| (fig\d\d|realizations) \|", ln)]
    assert len(table) == len(res["rows"]) >= 20
    for r in res["rows"]:
        assert r["verdict"] in figkit.VERDICTS
        assert r["paper"] and r["computed"] and r["conditions"]
        # no "nan" shown to the reader (Fig 4's "smallest unstable mu ... nan", a
        # realization's "order nan over 1 points"): it says what there is instead
        for cell in ("computed", "fullbody"):
            assert not re.search(r"\bnan\b", r[cell] or "", re.I), (r["figure"], r[cell])
    # the page beside it: the same rows, a section per script with its PNGs, no network
    page = (out / "reproduction_report.html").read_text()
    assert res["html"] == str(out / "reproduction_report.html")
    assert page.count('<tr class="claim"') == len(table)
    for name in FIGURES:
        assert f'<section class="figure" id="{name}">' in page and f'src="{name}.png"' in page
    assert 'href="fig11b_basins.npz"' in page and 'src="fig11b_basins.png"' in page
    assert 'src="http' not in page and 'href="http' not in page


@pytest.mark.validation
def test_quick_inconclusive_rows_have_a_reason_and_are_counted_apart(quick_run):
    """The quick run marks the claims its settings cannot decide, each with its reason and
    the verdict its numbers alone give; the header counts them apart from the decided."""
    out, res = quick_run
    apart = [r for r in res["rows"] if r["verdict"] == figkit.INCONCLUSIVE]
    assert apart, "the quick run has claims it cannot decide (README)"
    lines = (out / "reproduction_report.md").read_text().splitlines()
    decided = [r for r in res["rows"] if r["verdict"] != figkit.INCONCLUSIVE]
    counts = {v: sum(r["verdict"] == v for r in decided) for v in figkit.DECIDED}
    line = next(ln for ln in lines if ln.startswith("- verdicts: "))
    assert (
        line
        == "- verdicts: "
        + ", ".join(f"{k}: {v}" for k, v in counts.items() if v)
        + f" ({len(decided)} of {len(res['rows'])} rows decided)"
    )
    line = next(ln for ln in lines if ln.startswith(f"- {figkit.INCONCLUSIVE}: "))
    assert line.startswith(f"- {figkit.INCONCLUSIVE}: {len(apart)}, not counted above")
    page = (out / "reproduction_report.html").read_text()
    assert f'<span class="n">{len(apart)}</span> {figkit.INCONCLUSIVE}</label></span>' in page
    for r in apart:
        assert len(r["reason"]) > 20 and r["reason"] in line, r
        assert r["quick_verdict"] in figkit.DECIDED, r
    for r in decided:
        assert r["reason"] == "" and r["quick_verdict"] == ""


@pytest.mark.validation
def test_report_numbers(quick_run):
    out, res = quick_run
    # Fig 2: eq 18 within 2 % of the numerics after 1000 periods; eq 22 level
    assert _row(res, "fig02", "eq 18 agrees")["value"] < 0.02
    assert _row(res, "fig02", "the momentum stabilises")["value"] < 0.03
    # eq 22's laws
    assert _row(res, "fig03", "eq 22: p ~")["value"] == pytest.approx(-1 / 3, abs=0.05)
    # Fig 5: growth per period equals the monodromy multiplier
    from sleigh_mj import chaos, preset

    lam = chaos.monodromy(preset("fig5a"))["multipliers"][0].real
    assert _row(res, "fig05", "s = 0: unbounded")["value"] == pytest.approx(lam, rel=1e-6)
    # Fig 9: symmetry loss near 0.765
    assert _row(res, "fig09", "symmetry-loss")["value"] == pytest.approx(0.765, abs=0.005)
    # Fig 11: Kaplan-Yorke dimensions 1.54 (a) and 1.17 (c); (b) reported as found
    assert _row(res, "fig11", "Kaplan-Yorke dimension, Fig 11a")["value"] == pytest.approx(
        1.54, abs=0.05
    )
    assert _row(res, "fig11", "Kaplan-Yorke dimension, Fig 11c")["value"] == pytest.approx(
        1.17, abs=0.02
    )
    b = _row(res, "fig11", "Kaplan-Yorke dimension, Fig 11b")
    assert (b["verdict"] == "reproduced") == (abs(b["value"] - 1.84) < 0.05)
    # Fig 11b: backed by a basin chart over starts (quick: 30 x 30), shares per attractor;
    # the Kaplan-Yorke rows carry the ensemble's between-start error
    basin = _row(res, "fig11", "attractors reached from a grid of starts, Fig 11b")
    assert "30 x 30" in basin["conditions"] and "quick" in basin["conditions"]
    assert (basin["verdict"] == "reproduced") == (basin["value"] > 0)
    # the row's shares are those of the basin chart it wrote, and they add up to all starts
    shares = [float(x) for x in re.findall(r"A\d+ [^:]*: ([\d.]+) %", basin["computed"])]
    assert shares and sum(shares) == pytest.approx(100.0, abs=0.05 * len(shares) + 1e-9)
    with np.load(out / "fig11b_basins.npz") as z:
        lab = z["basin"]
    assert lab.shape == (30, 30)
    assert 100 * (lab == 0).mean() == pytest.approx(shares[0], abs=0.05)
    assert "A1 fixed point" in basin["computed"] and basin["value"] == 0.0
    assert (
        "between-start error" in _row(res, "fig11", "Kaplan-Yorke dimension, Fig 11a")["computed"]
    )
    # Fig 13: nearly constant dimension under friction
    assert _row(res, "fig13", "the Kaplan-Yorke")["value"] < 0.1
    # physical knives: one row per realization for acceleration and for chaos
    # physical knives: the steady level over the quick 20 periods, as in the README's
    # 20-period numbers (within 10x), and the force within 1 % of eq 10a's largest
    for kn, level in (("damper", 1.6e-4), ("skate", 3.8e-3), ("wheel", 3.8e-4)):
        acc = _row(res, "realizations", f"{kn}: acceleration")
        assert abs(acc["value"]) <= level and acc["verdict"] == "reproduced", acc
        ferr = float(re.search(r"F error ([\d.]+)%", acc["fullbody"]).group(1))
        assert ferr <= 1.0
        cloud = _row(res, "realizations", f"{kn}: Fig 10g")
        assert 0 <= cloud["value"] < 0.5, cloud  # RMS p, q of the cloud: the same size
        # the chaos comparison at the robust point: one row a knife, against the band, with
        # the settings used; 40 periods a set cannot decide it
        band = _row(res, "realizations", f"{kn} at knife8: attractor statistics")
        assert (
            band["verdict"] == "inconclusive at quick resolution" and "40 periods" in band["reason"]
        )
        assert "equivalent change" in band["fullbody"] and "steps a period" in band["conditions"]
        assert ("'load': 4.0" in band["conditions"]) == (kn != "damper")
    # Fig 10: every panel's regular/chaotic character as the paper describes
    assert _row(res, "fig10", "Lyapunov exponents")["value"] == 1.0


def test_cli_figures_only_and_bad_name(tmp_path, capsys):
    assert (
        main(["figures", "--only", "fig04", "--quick", "--out-dir", str(tmp_path), "--json"]) == 0
    )
    js = json.loads(capsys.readouterr().out)
    assert js["pngs"] == [os.path.join(str(tmp_path), "fig04.png")]
    assert (tmp_path / "reproduction_report.md").exists()
    assert main(["figures", "--only", "fig99", "--out-dir", str(tmp_path / "x")]) == 2
    assert "--only" in capsys.readouterr().err


@pytest.mark.validation
def test_every_claim_of_the_report_is_a_claim_with_the_rows_verdict(quick_run):
    """The claims' tests (sleigh_mj.claims) at their caption points give the quick report's
    verdicts, row by row (for a row inconclusive at quick resolution, the verdict of its
    quick numbers alone): a row is reproduced when all its claims hold, and otherwise has
    the verdict of the claims that fail; every row of the paper's figures has a claim."""
    from sleigh_mj import claims, scrutiny

    _, res = quick_run
    by_row = {}
    for c in claims.CLAIMS.values():
        by_row.setdefault((c.figure, c.text), []).append(c)
    paper_rows = [r for r in res["rows"] if r["figure"] in FIGURES]
    assert {(r["figure"], r["claim"]) for r in paper_rows} == set(by_row)
    for r in paper_rows:
        mine = by_row[(r["figure"], r["claim"])]
        holds = {c.name: bool(scrutiny.evaluate(c, [c.point], workers=1)[0][0]) for c in mine}
        # an inconclusive row: the claims give the verdict of its quick numbers alone
        quick = r["quick_verdict"] or r["verdict"]
        if quick == "reproduced":
            assert all(holds.values()), (r["claim"], holds)
        else:
            failing = [c for c in mine if not holds[c.name]]
            assert failing and all(c.verdict(False) == quick for c in failing), r["claim"]


@pytest.mark.validation
def test_figures_scrutiny_adds_three_columns(tmp_path, capsys):
    argv = ["figures", "--only", "fig04", "--quick", "--scrutiny", "--out-dir", str(tmp_path)]
    assert main(argv + ["--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert "scrutiny" in js["seconds"]
    lines = (tmp_path / "reproduction_report.md").read_text().splitlines()
    head = next(line for line in lines if line.startswith("| figure"))
    assert head.endswith("| robustness | fragile | where a failing claim holds |")
    rows = [line for line in lines if line.startswith("| fig04")]
    assert len(rows) == 2
    page = (tmp_path / "reproduction_report.html").read_text()
    for col in ("robustness", "fragile", "where a failing claim holds"):
        assert f"<th>{col}</th>" in page
    cells = re.findall(r"<td>(\d+% \+- \d+% of 16)</td><td>(yes|no)</td><td>-</td></tr>", page)
    assert len(cells) == 2 and page.count('<tr class="claim"') == 2
    assert 'href="scrutiny/fig04-mass.json"' in page
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split(" | ")]
        assert len(cells) == 10 and re.fullmatch(r"\d+% \+- \d+% of 16", cells[7]), cells[7:]
        assert cells[8] in ("yes", "no") and cells[9] == "-"  # both hold
    assert sorted(os.listdir(tmp_path / "scrutiny")) == [
        "fig04-frictionless.json",
        "fig04-mass.json",
    ]
    r = json.loads((tmp_path / "scrutiny" / "fig04-frictionless.json").read_text())
    assert r["robustness"]["share"] == 1.0 and r["settings"]["samples"] == 16
    # run again: the finished results are reused as they are
    assert main(argv + ["--json"]) == 0
    capsys.readouterr()
    again = json.loads((tmp_path / "scrutiny" / "fig04-frictionless.json").read_text())
    assert again == r
