"""The jampack Python module against the jampack command line on the same inputs.

Every compute object runs the library code the CLI runs (analysis/, core/sq_fit.hpp), so their
results are equal bit for bit: the CLI writes doubles with 17 significant digits, which float()
reads back exactly. Run by ctest (test_python) with PYTHONPATH=build/python and JAMPACK_BINARY set.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import jampack

SOURCE = os.environ.get("JAMPACK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("JAMPACK_BINARY", os.path.join(SOURCE, "build", "jampack"))
PACKING = os.path.join(SOURCE, "cases", "packings", "jam_N4000_mus0.3.data.gz")  # LAMMPS-jammed, triclinic


def cli(*args):
    r = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def cli_status(*args):
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True).returncode


def table(path):
    """(header, rows as lists of strings) of a jampack CSV (# lines skipped)."""
    lines = [l.rstrip("\n") for l in open(path) if not l.startswith("#")]
    return lines[0].split(","), [l.split(",") for l in lines[1:] if l]


def column(path, name, kind=float):
    header, rows = table(path)
    k = header.index(name)
    return np.array([kind(r[k]) for r in rows])


@pytest.fixture(scope="module")
def snap():
    return jampack.read(PACKING)


def test_read_gives_the_file_as_arrays(snap):
    assert len(snap) == 4000 and snap.positions.shape == (4000, 3) and snap.positions.dtype == np.float64
    assert snap.radii.shape == (4000,) and np.all(snap.radii == 0.5)
    assert snap.ids.dtype == np.int64 and sorted(snap.ids) == list(range(1, 4001))
    assert snap.step == 440000
    H = snap.box.matrix
    assert H[1, 0] == 0 and H[2, 0] == 0 and H[2, 1] == 0  # LAMMPS's restricted triclinic form
    assert snap.box.volume == pytest.approx(np.linalg.det(H), rel=1e-14)
    assert not snap.positions.flags.writeable  # a view of the snapshot, read-only


def test_write_and_read_round_trip_every_format(snap, tmp_path):
    for name in ("s.h5", "s.data", "s.dump", "s.xyz", "s.data.gz"):
        jampack.write(str(tmp_path / name), snap)
        back = jampack.read(str(tmp_path / name))
        order, mine = np.argsort(back.ids), np.argsort(snap.ids)
        assert np.array_equal(back.ids[order], snap.ids[mine]), name
        assert np.array_equal(back.positions[order], snap.positions[mine]), name  # 17 digits in text, doubles in H5MD
        assert np.array_equal(back.radii[order], snap.radii[mine]), name
        assert np.array_equal(back.box.matrix, snap.box.matrix) and np.array_equal(back.box.origin, snap.box.origin)
    # A snapshot made from arrays, written and read back.
    box = jampack.Box(np.diag([4.0, 5.0, 6.0]), origin=(1.0, 2.0, 3.0))
    x = np.array([[1.5, 2.5, 3.5], [4.0, 6.0, 8.0]])
    jampack.write(str(tmp_path / "two.h5"), jampack.Snapshot(x, box, radii=[0.5, 0.25], ids=[7, 9]))
    two = jampack.read(str(tmp_path / "two.h5"))
    assert list(two.ids) == [7, 9] and np.array_equal(two.positions, x) and list(two.radii) == [0.5, 0.25]
    assert two.box.lengths == (4.0, 5.0, 6.0) and tuple(two.box.origin) == (1.0, 2.0, 3.0)


def test_structure_factor_equals_the_cli_bit_for_bit(snap, tmp_path):
    cases = [
        ([], dict(qmax=None)),
        (["--qmax", 2, "--method", "reference"], dict(qmax=2.0, method="reference")),
        (["--qmax", 12, "--fold", 3], dict(qmax=12.0, fold=3)),
        (["--qmax", 3, "--2d", "--slab", "25:31"], dict(qmax=3.0, dims=2, slab=(25.0, 31.0))),
    ]
    for args, kw in cases:
        out, pv = tmp_path / "sq.csv", tmp_path / "pv.csv"
        cli("sq", PACKING, "-o", out, "--per-vector", pv, "--threads", 2, *args)
        sq = jampack.StructureFactor(threads=2, **kw).compute(snap)
        assert np.array_equal(sq.q, column(out, "q_mean")), args
        assert np.array_equal(sq.S, column(out, "S_mean")), args
        assert np.array_equal(sq.S_sem, column(out, "S_sem")), args
        assert np.array_equal(sq.n_vectors, column(out, "n_vectors", int)), args
        per = sq.per_vector()
        for key, kind in (("h", int), ("k", int), ("l", int), ("qx", float), ("qy", float), ("qz", float),
                          ("q", float), ("S", float)):
            assert np.array_equal(per[key], column(pv, key, kind)), (args, key)
        if kw.get("method") != "reference":
            assert 0 < sq.check_n_compared and sq.check_max_abs_error <= 1e-6


def test_structure_factor_takes_arrays_of_other_tools(snap):
    a = jampack.StructureFactor(qmax=3.0).compute(snap)
    b = jampack.StructureFactor(qmax=3.0).compute(snap.box, np.array(snap.positions))
    assert np.array_equal(a.S, b.S)
    f32 = np.array(snap.positions, dtype=np.float32)  # converted to float64, the values kept
    d = jampack.StructureFactor(qmax=3.0, method="reference").compute(snap.box, f32)
    e = jampack.StructureFactor(qmax=3.0, method="reference").compute(snap.box, f32.astype(np.float64))
    assert np.array_equal(d.S, e.S)
    c = jampack.StructureFactor(qmax=3.0).compute(snap.box, snap.positions.tolist())  # any array-like
    assert np.array_equal(a.S, c.S)


def test_structure_factor_of_a_lattice_has_its_bragg_peak():
    # A simple cubic lattice of 6^3 points, spacing 1, in a box of 6: S = N on the lattice's own
    # reciprocal vectors (Miller indices of the box multiples of 6), 0 at every other box vector.
    g = np.arange(6, dtype=float)
    x = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T + 0.25
    box = jampack.Box(np.eye(3) * 6.0)
    per = jampack.StructureFactor(qmax=2 * np.pi * 1.01, method="reference").compute(box, x).per_vector()
    bragg = (per["h"] % 6 == 0) & (per["k"] % 6 == 0) & (per["l"] % 6 == 0)
    assert bragg.sum() == 6 and np.allclose(per["q"][bragg], 2 * np.pi, rtol=1e-15)
    assert np.allclose(per["S"][bragg], 216, rtol=1e-12)
    assert np.all(per["S"][~bragg] < 1e-20)


def test_coordination_equals_the_cli_bit_for_bit(snap, tmp_path):
    for args, kw in [(["--W", "4,8"], dict(W=[4, 8])),
                     (["--W", "5", "--slab", "25:31", "--count-self", "--sigma", "1.0"],
                      dict(W=[5], slab=(25.0, 31.0), count_self=True, sigma=1.0)),
                     (["--W", "4", "--method", "reference", "--phi", "0.6"], dict(W=[4], method="reference", phi=0.6))]:
        out = tmp_path / "c.csv"
        cli("coord", PACKING, "-o", out, "--threads", 2, *args)
        co = jampack.Coordination(**kw).compute(snap)
        assert co.n.shape == (len(column(out, "id")), len(kw["W"]))
        assert np.array_equal(snap.ids[co.rows], column(out, "id", int)), args
        for k, w in enumerate(kw["W"]):
            assert np.array_equal(co.n[:, k], column(out, f"n_W{w}", int)), args
            assert np.array_equal(co.c[:, k], column(out, f"c_W{w}")), args
        text = open(out).read()
        assert float(text.split("phi = ")[1].split(" ")[0]) == co.phi
        for k, w in enumerate(kw["W"]):  # the per-W summary lines
            line = text.split(f"# W = {w}: ")[1].split("\n")[0]
            assert f"mean c {co.mean[k]:.8f}, standard deviation {co.std[k]:.6g}" in line, line
            assert line.endswith(f"fraction outside 1 +- 0.01: {co.fraction_outside[k]:.6g}"), line


def test_rdf_equals_the_cli_bit_for_bit(snap, tmp_path):
    out = tmp_path / "g.csv"
    cli("rdf", PACKING, "--rmax", 5, "--dr", 0.02, "-o", out)
    g = jampack.RDF(rmax=5.0, dr=0.02).compute(snap)
    assert np.array_equal(g.r, column(out, "r"))
    assert np.array_equal(g.g, column(out, "g"))
    assert np.array_equal(g.pair_count, column(out, "pair_count", int))
    assert g.pair_count.sum() > 0 and "identical" in g.gate


def test_fit_and_prepeak_equal_the_cli(snap, tmp_path):
    sq_csv, fit, peak = tmp_path / "sq.csv", tmp_path / "fit.json", tmp_path / "peak.json"
    cli("sq", PACKING, "-o", sq_csv, "--qmax", 10)
    cli("fit", sq_csv, "--q-range", "1:4", "-o", fit)
    q, S, e = column(sq_csv, "q_mean"), column(sq_csv, "S_mean"), column(sq_csv, "S_sem")
    n = column(sq_csv, "n_vectors", int)
    ours = jampack.fit_low_q(q, S, e, q_range=(1.0, 4.0), n_vectors=n)
    theirs = json.load(open(fit))
    for key in ("A", "A_err", "B", "B_err", "cov_AB", "chi2_dof", "q_min", "q_max", "n_bins", "n_vectors"):
        assert ours[key] == theirs[key], key
    # A "prepeak" that is there: the primary peak over the line through q = 1..4.
    cli("prepeak", sq_csv, "--fit", fit, "--q-range", "5:9.5", "-o", peak)
    p_ours = jampack.prepeak(q, S, e, q_range=(5.0, 9.5), baseline=ours, n_vectors=n)
    p_theirs = json.load(open(peak))
    for key in ("q_peak", "q_peak_err", "height", "height_err", "fwhm", "fwhm_err", "excess", "excess_err"):
        assert p_ours[key] == p_theirs[key], key
    with pytest.raises(jampack.InputError, match="q_range: expected \\(q_min, q_max\\), got None"):
        jampack.fit_low_q(q, S, e, q_range=None)


def test_inputs_are_checked_with_clear_errors(snap):
    box = snap.box
    with pytest.raises(jampack.InputError, match=r"positions: expected an array of shape \(N, 3\), got shape \(3, 2\)"):
        jampack.Snapshot(np.zeros((3, 2)), box)
    with pytest.raises(ValueError, match="element 2 is nan"):
        jampack.StructureFactor().compute(box, np.array([[0.0, 0.0, np.nan]]))
    with pytest.raises(jampack.InputError, match="dtype"):
        jampack.Snapshot(np.array([["a", "b", "c"]]), box)
    with pytest.raises(jampack.InputError, match="radii: expected an array of shape \\(2,\\)"):
        jampack.Snapshot(np.zeros((2, 3)) + 23, box, radii=[0.5])
    with pytest.raises(jampack.InputError, match="appears more than once"):
        jampack.Snapshot(np.zeros((2, 3)) + 23, box, ids=[3, 3])
    with pytest.raises(jampack.InputError, match="cell lengths from the box"):
        jampack.Snapshot(np.array([[1e300, 0.0, 0.0]]), box)
    with pytest.raises(jampack.InputError, match="restricted triclinic|upper triangular"):
        jampack.Box(np.array([[1.0, 0, 0], [0.5, 1, 0], [0, 0, 1]]))
    with pytest.raises(jampack.InputError, match="'fastest': expected 'fast' or 'reference'"):
        jampack.Coordination(method="fastest")
    with pytest.raises(jampack.InputError, match="given twice"):
        jampack.Coordination(W=[8, 8])
    with pytest.raises(jampack.InputError, match="no wavevector"):
        jampack.StructureFactor(qmax=0.1).compute(snap)
    with pytest.raises(jampack.InputError, match="reaches half the smallest perpendicular width"):
        jampack.RDF(rmax=100.0).compute(snap)
    with pytest.raises(jampack.InputError, match="no radii; give the diameter unit sigma"):
        jampack.Coordination(W=[4]).compute(box, snap.positions)


def test_each_error_type_is_raised_with_its_message(snap, tmp_path):
    assert issubclass(jampack.InputError, ValueError) and issubclass(jampack.NumericalError, ArithmeticError)
    assert issubclass(jampack.ResourceError, MemoryError) and issubclass(jampack.CheckFailed, RuntimeError)
    with pytest.raises(jampack.ResourceError, match="would need .* GB"):
        jampack.StructureFactor(qmax=1e4).compute(snap)
    with pytest.raises(jampack.NumericalError, match="below what a width-16 ES kernel reaches"):
        jampack.StructureFactor(qmax=2.0, tol=1e-15).compute(snap)
    with pytest.raises(jampack.OutputError, match="No such file or directory"):
        jampack.write(str(tmp_path / "missing" / "x.data"), snap)
    with pytest.raises(jampack.InputError, match="no such file|cannot open|does not exist"):
        jampack.read(str(tmp_path / "absent.data"))
    # CheckFailed: a fast kernel that disagrees with its reference cannot be provoked from outside;
    # the module's translator is exercised through its test hook.
    with pytest.raises(jampack.CheckFailed, match="hook message"):
        jampack._raise_for_test("CheckFailed", "hook message")


def test_arrays_of_an_mdanalysis_loaded_h5md(snap, tmp_path):
    """The README's example: positions and cell of an H5MD file read by MDAnalysis (float32
    positions, the cell as lengths and angles) give the S(q) of jampack's own reading to float32
    rounding, and the same window counts but for pairs within that rounding of a window's edge."""
    mda = pytest.importorskip("MDAnalysis")
    from MDAnalysis.coordinates.H5MD import H5MDReader
    from MDAnalysis.lib.mdamath import triclinic_vectors
    path = str(tmp_path / "p.h5")
    jampack.write(path, snap)
    ts = H5MDReader(path, convert_units=False)[0]
    box = jampack.Box(triclinic_vectors(ts.dimensions).T, origin=snap.box.origin)
    assert np.allclose(box.matrix, snap.box.matrix, rtol=0, atol=1e-5)  # the cell through float32 lengths and angles
    ours = jampack.StructureFactor(qmax=1.5, method="reference").compute(snap)
    theirs = jampack.StructureFactor(qmax=1.5, method="reference").compute(box, ts.positions)
    assert np.array_equal(ours.n_vectors, theirs.n_vectors)
    assert np.max(np.abs(ours.S - theirs.S)) < 1e-3  # |dS| ~ 2 q |dx| sqrt(N S): 1e-6 relative positions
    co_ours = jampack.Coordination(W=[8]).compute(snap).n[:, 0]  # the file's order in both
    co_theirs = jampack.Coordination(W=[8], sigma=1.0, phi=float(np.pi / 6 * len(snap) / snap.box.volume)).compute(
        box, ts.positions).n[:, 0]
    assert np.mean(co_ours == co_theirs) > 0.99


def test_forces_equal_the_cli_bit_for_bit(snap, tmp_path):
    case = os.path.join(SOURCE, "cases", "jam_mus0.3.toml")
    for kernel in ("reference", "fast"):
        out = tmp_path / "f.csv"
        cli("forces", PACKING, "--case", case, "--kernel", kernel, "--stress", "-o", out)
        f = jampack.Forces(case, kernel=kernel).compute(snap)
        assert np.array_equal(snap.ids, column(out, "id", int))
        for k, c in enumerate("xyz"):
            assert np.array_equal(f.force[:, k], column(out, "f" + c)), (kernel, c)
            assert np.array_equal(f.torque[:, k], column(out, "t" + c)), (kernel, c)
        assert np.array_equal(f.contacts, column(out, "z", int))
        assert np.array_equal(f.particle_virial[:, 0, 1], column(out, "wxy"))
        text = open(out).read()
        P = float(text.split("; P = ")[1].split("\n")[0])
        assert (f.stress[0, 0] + f.stress[1, 1] + f.stress[2, 2]) / 3 == P  # the CLI's trace / 3, 17 digits
        # Newton's third law: the pair forces of a periodic packing sum to zero.
        assert np.max(np.abs(f.force.sum(axis=0))) < 1e-12 * np.max(np.abs(f.force)) * len(snap)
    with pytest.raises(jampack.InputError, match="kernel 'exact'"):
        jampack.Forces(case, kernel="exact")
    # The springs of a state: a data file has none (a run's final.h5 has: tests/test_pour.cpp).
    with pytest.raises(jampack.InputError, match="carries no springs"):
        jampack.Forces(case, springs="state").compute(snap)
    with pytest.raises(jampack.InputError, match="springs 'old'"):
        jampack.Forces(case, springs="old")
    assert cli_status("forces", PACKING, "--case", case, "--springs", "state", "-o", tmp_path / "s.csv") == 2  # an input error
    assert not (tmp_path / "s.csv").exists()


def h5_arrays(path):
    """Every dataset of a jampack H5MD file but the provenance: particles, box, observables, springs."""
    h5py = pytest.importorskip("h5py")
    out = {}
    with h5py.File(path, "r") as f:
        def take(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("h5md"):
                out[name] = obj[()]
        f.visititems(take)
    assert any(k.startswith("particles/all/position") for k in out), list(out)
    return out


def same_arrays(a, b):
    assert a.keys() == b.keys() and a, (sorted(a), sorted(b))
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_run_writes_the_files_of_the_cli(tmp_path):
    case = tmp_path / "short.toml"
    text = open(os.path.join(SOURCE, "cases", "small", "jam_mus0.3_N1000.toml")).read()
    text = text.replace("max_steps = 2000000", "max_steps = 3000").replace("snapshots = [100000, 200000]",
                                                                           "snapshots = [1000, 3000]")
    assert "max_steps = 3000" in text and "snapshots = [1000, 3000]" in text
    case.write_text(text)
    cli("run", case, "-o", tmp_path / "cli", "--threads", 2)
    r = jampack.run(str(case), str(tmp_path / "py"), threads=2)
    assert r["particles"] == 1000 and r["stages"] == 2 and r["steps"] == 5000
    rows = lambda d: [l for l in open(d / "thermo.csv") if not l.startswith("#")]
    assert rows(tmp_path / "cli") == rows(tmp_path / "py")  # every thermo row, bit for bit
    same_arrays(h5_arrays(tmp_path / "cli" / "final.h5"), h5_arrays(tmp_path / "py" / "final.h5"))
    same_arrays(h5_arrays(tmp_path / "cli" / "snapshots.h5"), h5_arrays(tmp_path / "py" / "snapshots.h5"))
    same_arrays(h5_arrays(tmp_path / "cli" / "checkpoint.h5"), h5_arrays(tmp_path / "py" / "checkpoint.h5"))
    strip = lambda p: [l for l in open(p) if not l.startswith("#")]
    assert strip(tmp_path / "cli" / "final.data") == strip(tmp_path / "py" / "final.data")
    # A packing to ship: ids, radii, positions and the box as the state had them, nothing of its dynamics.
    cli("convert", tmp_path / "py" / "final.h5", tmp_path / "ship.h5", "--positions-only")
    full, ship = h5_arrays(tmp_path / "py" / "final.h5"), h5_arrays(tmp_path / "ship.h5")
    assert any(k.startswith("jampack/contact_history") for k in full) and "particles/all/velocity/value" in full
    assert not any(k.startswith("jampack/") for k in ship) and "particles/all/velocity/value" not in ship
    assert "particles/all/force/value" not in ship
    for k in ("particles/all/position/value", "particles/all/id/value", "particles/all/radius/value",
              "particles/all/box/edges/value"):
        assert np.array_equal(full[k], ship[k]), k
    with pytest.raises(jampack.OutputError, match="out_dir"):  # a fresh run into a finished run's directory
        jampack.run(str(case), str(tmp_path / "py"))
    with pytest.raises(jampack.InputError, match="restart .*its run is complete"):
        jampack.run(str(case), str(tmp_path / "py"), restart=str(tmp_path / "py" / "checkpoint.h5"))
    with pytest.raises(jampack.InputError, match="restart and overwrite"):
        jampack.run(str(case), str(tmp_path / "py"), restart=str(tmp_path / "py" / "checkpoint.h5"), overwrite=True)
    # Python's own SIGINT handling is back after a run, and the OpenMP default is as before.
    import signal
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs between bytecodes
            pass


def test_sigint_during_run_writes_the_checkpoint_and_raises_keyboard_interrupt(tmp_path):
    import signal
    import sys
    import time
    case = tmp_path / "long.toml"
    text = open(os.path.join(SOURCE, "cases", "small", "jam_mus0.3_N1000.toml")).read()
    text = text.replace("max_steps = 2000000", "max_steps = 60000").replace("thermo_every = 10000", "thermo_every = 2000")
    case.write_text(text.replace("snapshots = [100000, 200000]", "snapshots = [20000]"))
    script = tmp_path / "run.py"
    script.write_text(f"""
import sys, jampack
try:
    jampack.run({str(case)!r}, {str(tmp_path / 'out')!r}, threads=1)
    print('completed')
except KeyboardInterrupt as e:
    print('interrupted:', e)
    r = jampack.run({str(case)!r}, {str(tmp_path / 'out')!r}, threads=1, restart={str(tmp_path / 'out' / 'checkpoint.h5')!r})
    print('continued', r['steps'] > 0)
""")
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    log = tmp_path / "out" / "thermo.csv"
    deadline = time.time() + 60
    rows = lambda: len([l for l in open(log) if not l.startswith("#")]) if log.exists() else 0
    while time.time() < deadline and rows() < 4 and p.poll() is None:
        time.sleep(0.2)  # the gate has passed and the run is stepping
    assert rows() >= 4 and p.poll() is None, "the run did not start stepping in time"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=600)
    assert "interrupted: jampack.run stopped by signal 2; checkpoint" in out, out + err
    assert "continued True" in out, out + err
    assert "stopped by signal 2" in open(tmp_path / "out" / "run.log").read()
    # The interrupted and continued run ends where the uninterrupted one does, bit for bit.
    cli("run", case, "-o", tmp_path / "ref", "--threads", 1)
    same_arrays(h5_arrays(tmp_path / "ref" / "final.h5"), h5_arrays(tmp_path / "out" / "final.h5"))
    rows_of = lambda d: [l for l in open(d / "thermo.csv") if not l.startswith("#")]
    assert rows_of(tmp_path / "ref") == rows_of(tmp_path / "out")


def test_a_second_run_in_the_same_process_is_refused_while_one_runs(tmp_path):
    import threading
    import time
    case = tmp_path / "c.toml"
    text = open(os.path.join(SOURCE, "cases", "small", "jam_mus0.3_N1000.toml")).read()
    text = text.replace("max_steps = 2000000", "max_steps = 40000").replace("thermo_every = 10000", "thermo_every = 2000")
    case.write_text(text.replace("snapshots = [100000, 200000]", "snapshots = [20000]"))
    done = {}
    worker = threading.Thread(target=lambda: done.setdefault("r", jampack.run(str(case), str(tmp_path / "a"), threads=1)))
    worker.start()
    log = tmp_path / "a" / "thermo.csv"
    deadline = time.time() + 60
    while time.time() < deadline and not log.exists():
        time.sleep(0.05)  # the first run holds the process's run lock from before its directory exists
    assert log.exists() and worker.is_alive(), "the first run did not start in time"
    with pytest.raises(jampack.CheckFailed, match="another jampack.run is running in this process"):
        jampack.run(str(case), str(tmp_path / "b"), threads=1)
    worker.join(timeout=600)
    assert done["r"]["steps"] == 42000 and not (tmp_path / "b").exists()
