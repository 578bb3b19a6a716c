"""Charts (``sleigh_mj.chaos.charts``): the grids, their checks and their pictures, and a chart's
parts under hostile use (a second run, a signal, damaged parts or manifest)."""

import json
import math
import os
import signal
import subprocess
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import PY, cli, files, refused, sigterm_when

from sleigh_mj import SleighParams, chaos, charts, kernels, preset, reduced
from sleigh_mj.cli import main
from sleigh_mj.errors import ArgumentError
from sleigh_mj.runtime import io as _io


def _drawn(monkeypatch):
    """Record, for every PNG ``plot_chart`` writes, the pixels inside its main axes (their
    frame left out) and the axes' limits."""
    seen = []
    real = _io.save_png

    def capture(fig, path, **kw):
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(float)
        ax = fig.axes[0]
        (x0, y0), (x1, y1) = ax.get_window_extent().get_points()
        h = rgba.shape[0]
        inner = rgba[int(h - y1) + 3 : int(h - y0) - 3, int(x0) + 3 : int(x1) - 3]
        seen.append(
            {
                "pixels": inner,
                "xlim": ax.get_xlim(),
                "ylim": ax.get_ylim(),
                "xticks": list(ax.get_xticks()),
                "yticks": list(ax.get_yticks()),
            }
        )
        return real(fig, path, **kw)

    monkeypatch.setattr(_io, "save_png", capture)
    return seen


def _result(kind, xs, ys):
    shape = (len(ys), len(xs))
    res = {"x": np.asarray(xs, float), "y": np.asarray(ys, float)}
    if kind == "instability":
        res["multiplier_abs"] = np.stack(
            [np.geomspace(0.5, 2, shape[0] * shape[1]).reshape(shape), np.full(shape, 0.5)]
        )
        res["unstable"] = res["multiplier_abs"][0] > 1
        res["finite"] = np.ones(shape, bool)
        return res
    res["L1"] = np.linspace(-0.5, 0.5, shape[0] * shape[1]).reshape(shape)
    res["L2"] = res["L1"] - 1
    res["L1_err"] = np.full(shape, 0.01)
    res["escaped"] = np.zeros(shape, bool)
    if kind == "regime":
        res["regime"] = np.arange(shape[0] * shape[1]).reshape(shape).astype(np.int16) % 5
    if kind == "basins":
        res["regime"] = np.ones(shape, np.int16)
        res["basin"] = np.arange(shape[0] * shape[1]).reshape(shape) % 2
        res["attractors"] = [{"label": f"fixed point {i}", "share": 0.5} for i in range(2)]
    return res


@pytest.mark.parametrize("kind", ["lyapunov", "regime", "instability", "basins"])
@pytest.mark.parametrize(
    "xs, ys",
    [
        ([0.2], [0.001, 0.0015, 0.002]),
        ([0.2, 0.225, 0.25], [0.001]),
        ([0.0], [-2.0, 2.0]),
        ([0.3, 0.3], [1e308, 1e308]),
    ],
    ids=["one-column", "one-row", "at-zero", "start-equals-stop"],
)
def test_a_chart_with_one_value_on_an_axis_is_drawn(tmp_path, monkeypatch, kind, xs, ys):
    """COUNT 1 (or START == STOP) on an axis: a one-row or one-column image around the
    value, with its tick, and no warning (the extent used to be singular: a blank plot and
    matplotlib's warning)."""
    seen = _drawn(monkeypatch)
    res = _result(kind, xs, ys)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        charts.plot_chart(res, kind=kind, x_name="mu", y_name="nu1", path=str(tmp_path / "c.png"))
    got = seen[0]
    assert got["pixels"].std(axis=(0, 1)).max() > 20  # the cells are drawn, not a blank
    for vals, lim, ticks in ((xs, got["xlim"], got["xticks"]), (ys, got["ylim"], got["yticks"])):
        top = max(abs(v) for v in vals)  # (values from 1e300 on are drawn in powers of ten)
        unit = 10.0 ** math.floor(math.log10(top)) if top >= 1e300 else 1.0
        assert np.isfinite(lim).all() and lim[0] < lim[1]
        assert lim[0] <= vals[0] / unit <= lim[1]
        if vals[0] == vals[-1]:
            assert ticks == [vals[0] / unit]
    assert (tmp_path / "c.png").stat().st_size > 1000


def test_cli_chart_with_count_one_writes_a_one_column_picture(tmp_path, monkeypatch, capsys):
    seen = _drawn(monkeypatch)
    png = tmp_path / "c.png"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert (
            main(
                [
                    "chart",
                    "--kind",
                    "lyapunov",
                    "--preset",
                    "fig10g",
                    "--x",
                    "mu:0.2:0.25:1",
                    "--y",
                    "nu1:0.001:0.002:3",
                    "--transient",
                    "2",
                    "--periods",
                    "10",
                    "--workers",
                    "1",
                    "--out",
                    str(tmp_path / "c.npz"),
                    "--png",
                    str(png),
                    "--json",
                ]
            )
            == 0
        )
    assert json.loads(capsys.readouterr().out)["shape"] == [3, 1]
    assert seen[0]["pixels"].std(axis=(0, 1)).max() > 20 and seen[0]["xticks"] == [0.2]
    assert png.stat().st_size > 1000


def test_orbit_diagram_of_one_value_shows_its_exponents(tmp_path, monkeypatch):
    # one value of the varied parameter: the exponents are drawn as points (a line through
    # one point draws nothing), and no warning
    seen = []
    real = _io.save_png
    monkeypatch.setattr(
        _io,
        "save_png",
        lambda fig, path, **kw: (
            seen.append([ln.get_marker() for ln in fig.axes[1].lines[:2]]),
            real(fig, path, **kw),
        )[1],
    )
    res = {
        "values": np.array([0.8]),
        "q": np.array([[0.1, 0.2, 0.3]]),
        "escaped": np.array([False]),
        "exponents": np.array([[-0.1, -0.5]]),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        charts.plot_orbit_diagram(res, name="mu", path=str(tmp_path / "o.png"))
    assert seen == [["o", "o"]]


def _one_line_refusal(capsys, argv, words):
    assert main(argv) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], cap.err
    assert cap.out == ""
    return lines[0]


@pytest.mark.parametrize("png", [False, True], ids=["npz", "npz+png"])
def test_axis_whose_span_overflows_is_refused_before_any_work(tmp_path, capsys, png):
    # p0 from -1e308 to 1e308: STOP - START is inf, so the grid was [nan, inf, 1e308] and
    # every start an "escape" (exit 0), or exit 2 from the picture after b.npz was written
    argv = [
        "chart",
        "--kind",
        "basins",
        "--preset",
        "fig11b",
        "--x",
        "p0:-1e308:1e308:3",
        "--y",
        "q0:-2:2:2",
        "--out",
        str(tmp_path / "b.npz"),
    ]
    argv += ["--png", str(tmp_path / "b.png")] if png else []
    line = _one_line_refusal(
        capsys,
        argv,
        "--x: START and STOP must be less than 1.8e+308 "
        "apart (STOP - START finite), got -1e+308 and 1e+308",
    )
    assert line.startswith("sleigh-mj chart: ")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match=r"^y: START and STOP must be less than 1\.8e\+308"):
        charts.chart(
            "basins",
            preset("fig11b"),
            ("p0", -2.0, 2.0, 2),
            ("q0", 1.7e308, -1.7e308, 3),
            out=str(tmp_path / "c.npz"),
        )
    with pytest.raises(ValueError, match=r"^x: START and STOP"):
        charts.basins(
            preset("fig11b"), (-1e308, 1e308, 3), (-2.0, 2.0, 2), out=str(tmp_path / "d.npz")
        )
    assert list(tmp_path.iterdir()) == []
    # the picture's path is checked before the run as well: nothing is computed or written
    (tmp_path / "dir.png").mkdir()
    _one_line_refusal(
        capsys,
        [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.2:0.3:2",
            "--y",
            "nu1:0.1:0.2:2",
            "--out",
            str(tmp_path / "e.npz"),
            "--png",
            str(tmp_path / "dir.png"),
        ],
        "--png",
    )
    assert [p.name for p in tmp_path.iterdir()] == ["dir.png"]


def test_axis_up_to_the_largest_float_is_charted_and_drawn(tmp_path, monkeypatch, capsys):
    # a finite span next to the largest float: computed (those starts escape) and drawn in
    # units of 1e308 (matplotlib's tick arithmetic overflowed there), without a warning
    seen = _drawn(monkeypatch)
    labels = []
    real = _io.save_png
    monkeypatch.setattr(
        _io,
        "save_png",
        lambda fig, path, **kw: (labels.append(fig.axes[0].get_xlabel()), real(fig, path, **kw))[1],
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert (
            main(
                [
                    "chart",
                    "--kind",
                    "basins",
                    "--preset",
                    "fig11b",
                    "--x",
                    "p0:0:1.7e308:3",
                    "--y",
                    "q0:-2:2:2",
                    "--transient",
                    "2",
                    "--periods",
                    "2",
                    "--workers",
                    "1",
                    "--out",
                    str(tmp_path / "b.npz"),
                    "--png",
                    str(tmp_path / "b.png"),
                    "--json",
                ]
            )
            == 0
        )
    js = json.loads(capsys.readouterr().out)
    assert js["escaped"] == 4  # the starts at 8.5e307 and 1.7e308
    assert labels[0].endswith("(x 1e+308)") and seen[0]["xlim"] == (0.0, 1.7)
    assert seen[0]["pixels"].std(axis=(0, 1)).max() > 20


# --- hostile input (moved from test_hostile_input.py) ---
# A chart in use, stopped, or with damaged parts or manifest, through ``main`` or a
# subprocess; the library's ValueErrors.  Refusals are one line (``conftest.refused``) and
# leave no file (``conftest.files``).  Docstrings name the row of the hostile-input table.

CHART = [
    "chart",
    "--kind",
    "lyapunov",
    "--x",
    "mu:0.8:0.85:5",
    "--y",
    "nu1:0.3:0.4:7",
    "--preset",
    "fig8",
    "--transient",
    "5",
    "--periods",
    "10",
    "--workers",
    "1",
]


def test_chart_in_use_is_refused_naming_the_process(tmp_path, capfd):
    """Row 8: a live process's lock refuses the run, naming it; a dead one's is taken over."""
    out = tmp_path / "conc.npz"
    parts = Path(str(out) + ".parts")
    parts.mkdir()
    other = subprocess.Popen(["sleep", "60"])
    try:
        (parts / "lock").write_text(f"{other.pid}\n")
        line = refused(
            cli(CHART + ["--out", out, "--json"], capfd),
            match=rf"--out .* is in use by process {other.pid} \(lock .*lock\)",
        )
        assert "wait for it" in line
        assert files(tmp_path) == ["conc.npz.parts", "conc.npz.parts/lock"]
    finally:
        other.kill()
        other.wait()
    # a lock left by a process that has ended is taken over
    code, o, err = cli(CHART + ["--out", out, "--json"], capfd)
    assert code == 0, err
    assert files(tmp_path) == ["conc.npz"]


@pytest.mark.validation
def test_two_identical_charts_at_once_second_refused_first_stops_clean(tmp_path):
    """Row 8: the second of two identical runs is refused, naming the first; the first,
    stopped by SIGTERM, leaves its finished parts and no temporary file or lock."""
    out = tmp_path / "conc.npz"
    args = PY + [
        "chart",
        "--kind",
        "lyapunov",
        "--x",
        "mu:0.8:0.85:8",
        "--y",
        "nu1:0.3:0.4:16",
        "--preset",
        "fig8",
        "--transient",
        "10",
        "--periods",
        "200000",
        "--workers",
        "1",
        "--out",
        str(out),
        "--json",
    ]  # minutes: stopped by SIGTERM below
    a = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lock = Path(str(out) + ".parts/lock")
        t = time.time()
        while not lock.exists() and a.poll() is None and time.time() - t < 60:
            time.sleep(0.05)
        b = subprocess.run(args, capture_output=True, text=True, timeout=120)
        alive = a.poll() is None
        a.send_signal(signal.SIGTERM)
        ra = a.communicate(timeout=60)
    finally:
        a.kill()
    assert alive, ra[1]
    refused((b.returncode, b.stdout, b.stderr), match=rf"in use by process {a.pid}")
    refused((a.returncode, *ra), status=143, match=r"terminated \(SIGTERM\)")
    left = files(tmp_path)
    assert "conc.npz.parts/manifest.json" in left
    assert not [f for f in left if ".tmp" in f or f.endswith("lock")], left


def _interrupted_chart(tmp_path, interrupt_second_chunk, capfd):
    out = tmp_path / "c.npz"
    with interrupt_second_chunk():
        code, o, err = cli(CHART + ["--out", out], capfd)
    assert code == 130
    return out, Path(str(out) + ".parts")


def test_damaged_part_is_recomputed_with_a_note(tmp_path, capfd, interrupt_second_chunk):
    """Row 9: an empty or corrupt part is recomputed, with one line saying so; the chart
    equals an undisturbed one."""
    clean = tmp_path / "clean"
    clean.mkdir()
    assert cli(CHART + ["--out", clean / "c.npz", "--json"], capfd)[0] == 0
    ref = np.load(clean / "c.npz")["L1"]
    for damage in (b"", b"PK\x03\x04garbage"):
        out, parts = _interrupted_chart(tmp_path, interrupt_second_chunk, capfd)
        part = parts / "chunk000000.npz"
        part.write_bytes(damage)
        code, o, err = cli(CHART + ["--out", out, "--json"], capfd)
        assert code == 0, err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert f"chart part {part} was damaged" in err and "recomputing it" in err
        assert np.array_equal(np.load(out)["L1"], ref, equal_nan=True)
        assert files(tmp_path) == sorted(["c.npz", "clean", "clean/c.npz"])
        out.unlink()


def test_damaged_manifest_is_one_line_saying_what_to_do(tmp_path, capfd, interrupt_second_chunk):
    """Row 9: a manifest that is not the chart's JSON object is one line naming the folder
    to remove; nothing is touched."""
    out, parts = _interrupted_chart(tmp_path, interrupt_second_chunk, capfd)
    for text in ("{not json", "[1, 2]"):
        (parts / "manifest.json").write_text(text)
        before = files(tmp_path)
        refused(
            cli(CHART + ["--out", out, "--json"], capfd),
            match=rf"the chart's manifest {parts}/manifest.json is damaged .*remove the "
            rf"folder {parts}",
        )
        assert files(tmp_path) == before


@pytest.mark.validation
def test_sigterm_during_chart_keeps_finished_parts(tmp_path):
    """Row 14: SIGTERM during a chart is status 143 and one line; the finished parts and the
    manifest stay, no temporary file, lock or chart."""
    parts = tmp_path / "c.npz.parts"
    code, out, err = sigterm_when(
        PY
        + [
            "chart",
            "--kind",
            "lyapunov",
            "--x",
            "mu:0.8:0.85:8",
            "--y",
            "nu1:0.3:0.4:16",
            "--preset",
            "fig8",
            "--transient",
            "10",
            "--periods",
            "3000",
            "--workers",
            "2",
            "--out",
            "c.npz",
            "--json",
        ],
        tmp_path,
        lambda p: (
            parts.is_dir()
            and any(f.startswith("chunk") and f.endswith("0.npz") for f in os.listdir(parts))
        ),
    )
    refused((code, out, err), status=143, match=r"terminated \(SIGTERM\)")
    left = files(tmp_path)
    assert not [f for f in left if ".tmp" in f or f.endswith("/lock")], left
    assert "c.npz.parts/manifest.json" in left and "c.npz" not in left


def test_library_value_errors_are_one_line(tmp_path):
    """Row 12: the library's entry points (charts, chaos, reduced, crossval, params) raise
    one-line ValueErrors naming the Python argument, and write nothing."""
    from sleigh_mj import crossval

    prm = preset("fig10g")
    prms = kernels.pack(prm)[:, None]
    cases = [
        (lambda: crossval.simulate_fullbody(prm, samples=0), r"^samples must be an integer >= 2"),
        (lambda: crossval.simulate_fullbody(prm, samples=3), r"^samples must be even"),
        (lambda: SleighParams(a=1e200).J, r"^a must satisfy"),
        (
            lambda: chaos.lyapunov_batch(prms, [0], [0], periods=0),
            r"^periods must be an integer >= 1",
        ),
        (lambda: chaos.lyapunov_batch(prms, [0], [0], transient=-1), r"^transient must be"),
        (lambda: chaos.lyapunov_batch(prms, [0], [0], batches=1), r"^batches must be"),
        (lambda: chaos.lyapunov(prm, transient=-1), r"^transient must be an integer >= 0"),
        (lambda: reduced.poincare_map(prm, 0, 0, 3, on_escape="bogus"), r"on_escape must be"),
        (
            lambda: reduced.poincare_batch(prms, [0], [0], periods=-1),
            r"^periods must be an integer >= 0",
        ),
    ]
    for count in (0, -2, 1.5, True):
        cases.append(
            (
                lambda c=count: charts.orbit_diagram(prm, ("mu", 0.7, 0.8, c)),
                r"^vary must be NAME:START:STOP:COUNT",
            )
        )
        cases.append(
            (
                lambda c=count: charts.chart(
                    "lyapunov",
                    prm,
                    ("mu", 0.7, 0.8, c),
                    ("s", 0, 1, 2),
                    out=str(tmp_path / "c.npz"),
                ),
                r"^x must be NAME:START:STOP:COUNT",
            )
        )
    cases += [
        (
            lambda: charts.orbit_diagram(prm, ("mu", 0.7, 0.8, 2), transient=-1),
            r"^transient must be an integer >= 0",
        ),
        (lambda: charts.orbit_diagram(prm, ("bogus", 0.7, 0.8, 2)), r"^vary must be"),
        (
            lambda: charts.chart(
                "lyapunov", prm, ("mu", 0.5, 1.5, 3), ("s", 0, 1, 2), out=str(tmp_path / "c.npz")
            ),
            r"^x: mu must satisfy 0 < mu < 1, got 1\.5$",
        ),
        (
            lambda: charts.orbit_diagram(prm, ("mu", 0.7, 0.8, 10**8)),
            r"^vary count/transient/keep/lyap_periods: the run needs 158 GiB of memory",
        ),
        (
            lambda: charts.chart(
                "lyapunov",
                prm,
                ("mu", 0.7, 0.8, 2),
                ("s", 0, 1, 2),
                out=str(tmp_path / "c.npz"),
                transient=-1,
            ),
            r"^transient must be an integer >= 0",
        ),
        (
            lambda: charts.chart(
                "bogus", prm, ("mu", 0.7, 0.8, 2), ("s", 0, 1, 2), out=str(tmp_path / "c.npz")
            ),
            r"^kind must be one of",
        ),
    ]
    for f, match in cases:
        with pytest.raises(ArgumentError, match=match) as e:
            f()
        assert "\n" not in str(e.value) and "--" not in str(e.value)
    assert files(tmp_path) == []


def test_chart_refuses_an_out_that_is_not_npz_before_any_work(tmp_path):
    out = tmp_path / "c.txt"
    with pytest.raises(ValueError, match="out must name a .npz file"):
        charts.chart(
            "lyapunov",
            preset("fig8"),
            ("mu", 0.8, 0.85, 3),
            ("nu1", 0.3, 0.4, 3),
            transient=5,
            periods=10,
            workers=1,
            out=str(out),
        )
    assert list(tmp_path.iterdir()) == []


def test_chart_counts_sort_every_point_into_one_category():
    # a full-body lyapunov chart: the exponent decides (above ZERO_EXPONENT_TOL), a
    # warned point is warned even where it also escaped; a regime chart reads its codes
    tol = chaos.ZERO_EXPONENT_TOL
    res = {
        "L1": np.array([2 * tol, tol / 2, np.nan, 0.5, -0.1]),
        "escaped": np.array([False, False, True, True, False]),
        "warned": np.array([False, False, False, True, False]),
    }
    got = charts.counts(res, "lyapunov")
    assert got == {"chaotic": 1, "regular": 2, "undecided": 0, "escaped": 1, "warned": 1}
    codes = np.array([chaos.REGIMES["chaotic"], 1, chaos.REGIMES["undecided"], -1])
    reg = {"regime": codes, "escaped": codes == -1}
    assert charts.counts(reg, "regime") == {
        "chaotic": 1,
        "regular": 1,
        "undecided": 1,
        "escaped": 1,
        "warned": 0,
    }
    assert charts.counts(reg, "basins") == {}
