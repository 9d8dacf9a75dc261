"""The Python package against the command line (docs/python.md): the same
bytes, numpy arrays shaped like the sensors, errors with the command
line's message, the GIL released while it runs, an exact merge."""

import json
import threading
import time

import numpy as np
import pytest

import radsense
from conftest import ROOT, run_cli, without_timing

SCENE, SENSORS = "scenes/default.json", "sensors/default.json"


def test_a_run_is_the_command_lines_measurement_vector(tmp_path):
    out = tmp_path / "out.json"
    p = run_cli("run", SCENE, "--sensors", SENSORS, "--spp", 200, "--seed", 3, "-q", "-o", out)
    assert p.returncode == 0, p.stderr
    r = radsense.run(SCENE, SENSORS, spp=200, seed=3, threads=2)
    assert without_timing(r.json) == without_timing(out.read_text().rstrip("\n"))
    assert r.document["settings"]["spp"] == 200
    assert len(r.measurements) == 19


def test_arrays_pandas_and_camera_shapes():
    sensors = {
        "sensors": [
            {"name": "cam", "type": "thin_lens", "position": [0, -0.9, 1.0], "look_at": [0, 0.5, 0.8],
             "up": [0, 0, 1], "fov_deg": 80, "resolution": [32, 24]},
            {"name": "probe", "type": "irradiance_probe",
             "points": [{"position": [0, 0, 0.5], "normal": [0, 0, 1]},
                        {"position": [0.2, 0, 0.5], "normal": [0, 0, 1]}]},
        ]
    }
    r = radsense.run(SCENE, sensors, spp=16, estimator="path", seed=1)
    v, e = r.value("cam"), r.std_error("cam")
    assert v.shape == (24, 32) and e.shape == (24, 32)
    assert np.isfinite(v).all() and (v >= 0).all() and v.sum() > 0
    rows = [m for m in r.measurements if m["sensor"] == "cam"]
    # Row-major from the top: bin = row * W + column.
    assert v[1, 3] == rows[1 * 32 + 3]["value"]
    assert r.value("probe").shape == (2,)
    assert (r.samples("probe") == 16).all()
    assert set(r.status("cam").ravel()) <= {"ok", "unconverged"}
    df = r.to_pandas()
    assert len(df) == 32 * 24 + 2
    assert list(df.columns[:4]) == ["sensor", "bin", "value", "std_error"]
    assert r.unit("probe") == "W m^-2"
    with pytest.raises(KeyError):
        r.value("nope")


def test_dicts_give_the_values_of_the_files():
    scene = json.loads((ROOT / SCENE).read_text())
    sensors = json.loads((ROOT / SENSORS).read_text())
    a = radsense.run(SCENE, SENSORS, spp=64)
    b = radsense.run(scene, sensors, spp=64)
    strip = lambda r: [(m["value"], m["std_error"], m["status"]) for m in r.measurements]
    assert strip(a) == strip(b)
    assert b.document["scene"] == "<scene dict>"


def test_errors_carry_the_command_lines_message(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"shapes": [{"name": "a", "type": "disk", "center": [0, 0, 0]}]}')
    p = run_cli("run", bad, "--sensors", SENSORS, "--spp", 4)
    assert p.returncode == 2
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("radsense: error: ")
    with pytest.raises(radsense.InputError) as e:
        radsense.run(str(bad), SENSORS, spp=4)
    assert str(e.value) == line[len("radsense: error: "):]
    assert "bad.json" in str(e.value) and "shapes[0]" in str(e.value)
    with pytest.raises(radsense.InputError, match="does_not_exist.json"):
        radsense.run("scenes/does_not_exist.json", SENSORS, spp=4)
    with pytest.raises(radsense.InputError, match="<scene dict>"):
        radsense.run({"shapes": 3}, {"sensors": []}, spp=4)
    with pytest.raises(radsense.InputError, match="spp"):
        radsense.run(SCENE, SENSORS, spp=0)
    with pytest.raises(radsense.InputError, match="estimator"):
        radsense.run(SCENE, SENSORS, spp=4, estimator="magic")
    assert issubclass(radsense.InputError, Exception)


def test_the_gil_is_released_while_it_runs():
    done = threading.Event()
    out = {}

    def work():
        out["r"] = radsense.run(SCENE, SENSORS, spp=6000, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.2, "the run was too short to tell"
    # With the GIL held for the whole run, this thread could not wake up
    # until it returned.
    assert ticks > 0.2 * elapsed / 0.001 * 0.1, (ticks, elapsed)
    assert len(out["r"].measurements) == 19


def test_shards_merge_to_the_single_run(tmp_path):
    single = radsense.run(SCENE, SENSORS, spp=300, seed=5)
    parts = [radsense.run(SCENE, SENSORS, spp=300, seed=5, shard=(k, 3)) for k in range(3)]
    assert all(isinstance(p, radsense.Part) for p in parts)
    merged = radsense.merge(parts)
    assert without_timing(merged.json) == without_timing(single.json)
    # Through files and the command line's merge: the same bytes.
    paths = []
    for k, p in enumerate(parts):
        paths.append(tmp_path / f"p{k}.rsp")
        p.save(paths[-1])
    out = tmp_path / "m.json"
    q = run_cli("merge", *paths, "-q", "-o", out)
    assert q.returncode == 0, q.stderr
    assert without_timing(out.read_text().rstrip("\n")) == without_timing(single.json)
    assert without_timing(radsense.merge(paths).json) == without_timing(single.json)
    with pytest.raises(radsense.InputError, match="missing"):
        radsense.merge(parts[:2])
    with pytest.raises(radsense.InputError, match="again"):
        radsense.merge([parts[0], parts[1], parts[1], parts[2]])
    with pytest.raises(radsense.InputError, match="shard"):
        radsense.run(SCENE, SENSORS, rel_error=0.01, shard=(0, 2))


def test_dict_shards_merge_with_their_dicts():
    scene = json.loads((ROOT / SCENE).read_text())
    sensors = json.loads((ROOT / SENSORS).read_text())
    single = radsense.run(scene, sensors, spp=100)
    parts = [radsense.run(scene, sensors, spp=100, shard=(k, 2)) for k in range(2)]
    merged = radsense.merge(parts, scene=scene, sensors=sensors)
    assert without_timing(merged.json) == without_timing(single.json)
    sensors["sensors"][0]["name"] = "other"
    with pytest.raises(radsense.InputError):
        radsense.merge(parts, scene=scene, sensors=sensors)


def test_viewfactors():
    m = radsense.viewfactors("scenes/parallel_squares.json")
    n = len(m["names"])
    assert n >= 2 and len(m["matrix"]) == n and len(m["closure"]) == n
    assert all(0.0 <= f <= 1.0 for row in m["matrix"] for f in row)


def test_a_spectral_run_is_the_command_lines_with_channels(tmp_path):
    """A two-band scene with photopic and per-band sensors: the command
    line's bytes, and arrays per channel."""
    scene = json.loads((ROOT / "scenes/analytic/spectral_furnace.json").read_text())
    sensors = json.loads((ROOT / "sensors/analytic/spectral_furnace.json").read_text())
    out = tmp_path / "out.json"
    p = run_cli(
        "run", "scenes/analytic/spectral_furnace.json", "--sensors",
        "sensors/analytic/spectral_furnace.json", "--spp", 128, "-q", "-o", out,
    )
    assert p.returncode == 0, p.stderr
    r = radsense.run("scenes/analytic/spectral_furnace.json",
                     "sensors/analytic/spectral_furnace.json", spp=128)
    assert without_timing(r.json) == without_timing(out.read_text().rstrip("\n"))
    assert r.channels("meter") == ["400-500 nm", "500-600 nm"]
    assert r.channels("luminance") == ["V"]
    assert r.unit("luminance", "V") == "cd m^-2"
    assert r.value("meter", "500-600 nm").shape == (1,)
    with pytest.raises(KeyError):
        r.value("meter")
    assert "channel" in r.to_pandas().columns
    # Dicts give the same values as the files.
    d = radsense.run(scene, sensors, spp=128)
    assert d.value("luminance", "V")[0] == r.value("luminance", "V")[0]
    # estimator="auto": the pilots of the one run the bands share choose,
    # as on the command line, and the output says so.
    a = radsense.run("scenes/analytic/spectral_furnace.json",
                     "sensors/analytic/spectral_furnace.json", spp=256, estimator="auto")
    doc = json.loads(a.json)
    assert [c["sensor"] for c in doc["auto"]] == ["meter", "probe", "luminance"]
    assert any("chosen by pilots of the one run that every band shares" in n
               for n in doc["notes"])
    p = run_cli(
        "run", "scenes/analytic/spectral_furnace.json", "--sensors",
        "sensors/analytic/spectral_furnace.json", "--spp", 256, "--estimator", "auto",
        "-q", "-o", out,
    )
    assert p.returncode == 0, p.stderr
    cli_notes = json.loads(out.read_text())["notes"]
    def bands(notes):
        return [n for n in notes if n.startswith("spectral scene") or "chosen by pilots" in n]
    assert len(bands(cli_notes)) == 2 and bands(cli_notes) == bands(doc["notes"])
