#!/usr/bin/env python3
"""Compare radsense with Mitsuba 3 on a camera (issue 14).

Converts a radsense scene + sensor file (rectangles, disks, spheres,
triangles; diffuse materials; area emitters; a pinhole `thin_lens` radiance
camera; optionally a uniform environment) into a Mitsuba 3 scene dict,
checks the conversion, and renders both at equal wall time on the same
number of threads, against a long, cached Mitsuba `path` reference.

Commands (see `compare.py COMMAND --help`):

  check      pixel order / handedness (an asymmetric pair of emitters in the
             upper half of the view) and furnace tests (black: every surface
             emits L and reflects nothing; white: every surface keeps its
             reflectance ρ and emits L(1 − ρ) in an environment of L, lamps
             removed) rendered by both; every pixel must read L.
  reference  render (or load from the cache) the Mitsuba reference.
  compare    interleaved equal-time runs (A, B, C, A, B, C, ...): samples/s,
             relative RMSE, relative variance per sample, efficiency.

Nothing here is part of the Rust build or of CI. Set up with setup.sh.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import math
import os
import shlex
import struct
import subprocess
import sys
import resource
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
LLVM_CANDIDATES = [
    "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1",
    "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
    "/usr/lib/llvm-19/lib/libLLVM.so.19.1",
    "/usr/lib/llvm-19/lib/libLLVM-19.so",
]

mi = None  # the mitsuba module, imported by init_mitsuba
dr = None


# --------------------------------------------------------------------------
# Mitsuba set-up


def init_mitsuba(variant: str, threads: int) -> str:
    """Import Mitsuba, choose `variant` (falling back to scalar_rgb when the
    LLVM library is missing), set the thread count; returns the variant."""
    global mi, dr
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        for c in LLVM_CANDIDATES:
            if os.path.exists(c):
                os.environ["DRJIT_LIBLLVM_PATH"] = c
                break
    import drjit as _dr
    import mitsuba as _mi

    mi, dr = _mi, _dr
    try:
        mi.set_variant(variant)
    except Exception as e:  # noqa: BLE001 - report and fall back
        if variant.startswith("llvm"):
            print(f"note: variant {variant} unavailable ({e}); using scalar_rgb", file=sys.stderr)
            variant = "scalar_rgb"
            mi.set_variant(variant)
        else:
            raise
    mi.set_log_level(mi.LogLevel.Warn)
    dr.set_thread_count(threads)
    return variant


# --------------------------------------------------------------------------
# radsense files


def load_json(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def find_camera(sensors: dict, name: str | None) -> dict:
    """The thin_lens sensor named `name` (or the first one)."""
    cams = [s for s in sensors["sensors"] if s["type"] == "thin_lens"]
    if name is not None:
        cams = [s for s in cams if s["name"] == name]
    if not cams:
        raise SystemExit(f"no thin_lens camera {name or ''} in the sensor file")
    cam = cams[0]
    if cam.get("aperture_radius", 0) != 0 or cam.get("quantity", "radiance") != "radiance":
        raise SystemExit("only pinhole radiance cameras are converted")
    if "from_gltf" in cam:
        raise SystemExit("from_gltf cameras are not converted")
    return cam


def normalize(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def camera_frame(cam: dict):
    """(position, forward, right, up) of a radsense camera (docs/cameras.md):
    right = normalize(forward × up), up = right × forward."""
    pos = np.asarray(cam["position"], float)
    fwd = normalize(np.asarray(cam["look_at"], float) - pos)
    right = normalize(np.cross(fwd, cam["up"]))
    up = np.cross(right, fwd)
    return pos, fwd, right, up


def camera_only_sensors(cam: dict) -> dict:
    c = copy.deepcopy(cam)
    c.pop("image", None)
    return {"sensors": [c]}


# --------------------------------------------------------------------------
# Conversion to a Mitsuba scene dict


def spectrum(value: float) -> dict:
    return {"type": "spectrum", "value": float(value)}


def matrix_transform(cols, origin):
    """A ScalarTransform4f with the given 3 column vectors and translation."""
    m = np.eye(4)
    for i, c in enumerate(cols):
        m[:3, i] = c
    m[:3, 3] = origin
    return mi.ScalarTransform4f(m.tolist())


def orthonormal_basis(n: np.ndarray):
    """Two unit vectors t, b with t × b = n (n unit)."""
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t = normalize(np.cross(a, n))
    b = np.cross(n, t)
    return t, b


def write_ply(path: Path, positions, indices) -> None:
    """A binary little-endian PLY of a triangle mesh (positions as f32)."""
    p = np.asarray(positions, np.float32)
    idx = np.asarray(indices, np.int32)
    head = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(p)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(idx)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    with open(path, "wb") as f:
        f.write(head.encode())
        f.write(p.tobytes())
        for t in idx:
            f.write(struct.pack("<B3i", 3, *t))


def bsdf_dict(material: dict) -> dict:
    """radsense surfaces scatter on both sides: every BSDF is twosided."""
    if material["type"] != "diffuse":
        raise SystemExit(f"material type {material['type']} is not converted (diffuse only)")
    return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": spectrum(material["reflectance"])}}


def shape_dict(shape: dict, materials: dict, cache: Path) -> dict:
    """One radsense shape as a Mitsuba shape (emission on the front only)."""
    kind = shape["type"]
    if kind == "rectangle":
        # Mitsuba's rectangle is [-1, 1]² in z = 0 with normal +z: (x, y) ->
        # center + x u + y v, and the normal maps to normalize(u × v), the
        # front of radsense's rectangle (det > 0, so no flip).
        u, v = np.asarray(shape["u"], float), np.asarray(shape["v"], float)
        n = normalize(np.cross(u, v))
        d = {"type": "rectangle", "to_world": matrix_transform([u, v, n], shape["center"])}
    elif kind == "disk":
        n = normalize(shape["normal"])
        t, b = orthonormal_basis(n)
        r = float(shape["radius"])
        d = {"type": "disk", "to_world": matrix_transform([r * t, r * b, r * n], shape["center"])}
    elif kind == "sphere":
        d = {"type": "sphere", "center": [float(x) for x in shape["center"]], "radius": float(shape["radius"])}
    elif kind == "triangles":
        ply = cache / f"mesh_{hashlib.sha1(json.dumps(shape, sort_keys=True).encode()).hexdigest()[:16]}.ply"
        write_ply(ply, shape["positions"], shape["indices"])
        # Mitsuba's face normal is (p1 − p0) × (p2 − p0), like radsense's.
        d = {"type": "ply", "filename": str(ply), "face_normals": True}
    else:
        raise SystemExit(f"shape type {kind} is not converted")
    d["bsdf"] = bsdf_dict(materials[shape["material"]])
    em = shape.get("emission")
    if em and em.get("radiance", 0) > 0:
        if shape.get("two_sided", False):
            raise SystemExit(f"shape {shape['name']}: two-sided emission is not converted")
        d["emitter"] = {"type": "area", "radiance": spectrum(em["radiance"])}
    return d


def sensor_dict(cam: dict, spp: int, sampler: str = "independent") -> dict:
    """The pinhole camera: Mitsuba's look_at gives image-right = forward × up
    (the same frame as radsense's), fov along x, a box pixel filter (a
    pixel's footprint, as in radsense), rows from the top."""
    w, h = cam["resolution"]
    pos, fwd, _, up = camera_frame(cam)
    return {
        "type": "perspective",
        "fov": float(cam["fov_deg"]),
        "fov_axis": "x",
        "near_clip": 1e-4,
        "to_world": mi.ScalarTransform4f().look_at(
            origin=pos.tolist(), target=(pos + fwd).tolist(), up=up.tolist()
        ),
        "film": {
            "type": "hdrfilm",
            "width": int(w),
            "height": int(h),
            "rfilter": {"type": "box"},
            "pixel_format": "luminance" if "mono" in mi.variant() else "rgb",
        },
        "sampler": {"type": sampler, "sample_count": int(spp)},
    }


def mitsuba_scene_dict(scene: dict, cam: dict, cache: Path, integrator: dict, sampler: str = "independent") -> dict:
    d = {"type": "scene", "integrator": integrator, "sensor": sensor_dict(cam, 1, sampler)}
    for i, s in enumerate(scene["shapes"]):
        d[f"shape_{i}_{s['name']}"] = shape_dict(s, scene["materials"], cache)
    for i, light in enumerate(scene.get("lights", [])):
        if light["type"] == "environment":
            d[f"light_{i}"] = {"type": "constant", "radiance": spectrum(light["radiance"])}
        else:
            raise SystemExit(f"light type {light['type']} is not converted")
    return d


# --------------------------------------------------------------------------
# Rendering


@dataclass
class Image:
    """A rendered image: value per pixel (h × w), the standard error of each
    pixel when known, samples per pixel, render time [s]."""

    value: np.ndarray
    sigma: np.ndarray | None
    spp: int
    time_s: float
    wall_s: float
    extra: dict = field(default_factory=dict)
    cpu_s: float = math.nan  # CPU time of the renderer (all threads)


def luminance(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, np.float64)
    return a[..., 0] if a.shape[-1] == 1 else a.mean(axis=-1)  # grey scenes: R = G = B


def cpu_time(who=resource.RUSAGE_SELF) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def mitsuba_render(scene, spp: int, seed: int) -> np.ndarray:
    return luminance(np.array(mi.render(scene, spp=spp, seed=seed)))


def mitsuba_batches(scene, spp: int, batches: int, seed0: int, progress: bool = False) -> Image:
    """`batches` independent renders of `spp` each: the mean image and the
    per-pixel standard error of the mean from the batch spread."""
    t0 = time.perf_counter()
    s = s2 = 0.0
    for b in range(batches):
        x = mitsuba_render(scene, spp, seed0 + b)
        s = s + x
        s2 = s2 + x * x
        if progress and (b + 1) % 16 == 0:
            el = time.perf_counter() - t0
            print(f"  {b + 1}/{batches} batches, {el:.0f} s, about {el * (batches - b - 1) / (b + 1):.0f} s left", flush=True)
    t = time.perf_counter() - t0
    mean = s / batches
    var = np.maximum(s2 / batches - mean * mean, 0) * batches / max(batches - 1, 1)
    return Image(mean, np.sqrt(var / batches), spp * batches, t, t)


def mitsuba_equal_time(scene, seconds: float, chunk_spp: int, seed0: int, chunks: int | None = None) -> Image:
    """Chunks of `chunk_spp` until the next one would overrun `seconds`
    (radsense's --time rule), at least two; or exactly `chunks` chunks."""
    t0 = time.perf_counter()
    c0 = cpu_time()
    s = s2 = 0.0
    n = 0
    while True:
        x = mitsuba_render(scene, chunk_spp, seed0 + n)
        s = s + x
        s2 = s2 + x * x
        n += 1
        el = time.perf_counter() - t0
        if (n >= chunks) if chunks else (n >= 2 and el + el / n > seconds):
            break
    mean = s / n
    var = np.maximum(s2 / n - mean * mean, 0) * n / (n - 1)
    return Image(mean, np.sqrt(var / n), chunk_spp * n, el, el, cpu_s=cpu_time() - c0)


def radsense_binary(path: str | None) -> Path:
    p = Path(path) if path else REPO / "target" / "release" / "radsense"
    if not p.exists():
        raise SystemExit(f"{p} not found: run `cargo build --release` (or pass --radsense-bin)")
    return p


def radsense_run(
    binary: Path,
    scene: dict,
    cam: dict,
    workdir: Path,
    args: list[str],
    env: dict | None = None,
) -> Image:
    """Run radsense on `scene` with `cam` as the only sensor; reads the
    measurement vector (bin = row-major pixel index)."""
    scene_path = workdir / "scene.json"
    sens_path = workdir / "sensors.json"
    out_path = workdir / "out.json"
    scene_path.write_text(json.dumps(scene))
    sens_path.write_text(json.dumps(camera_only_sensors(cam)))
    cmd = [str(binary), "run", str(scene_path), "--sensors", str(sens_path), "-o", str(out_path), *args]
    e = dict(os.environ)
    e.update(env or {})
    t0 = time.perf_counter()
    c0 = cpu_time(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, env=e, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    cpu = cpu_time(resource.RUSAGE_CHILDREN) - c0
    if r.returncode != 0:
        raise SystemExit(f"radsense failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    out = load_json(out_path)
    w, h = cam["resolution"]
    val = np.zeros(w * h)
    sig = np.zeros(w * h)
    spp = 0
    for m in out["measurements"]:
        if m["sensor"] == cam["name"]:
            val[m["bin"]] = m["value"]
            sig[m["bin"]] = m["std_error"]
            spp = m["samples"]
    extra = {k: out[k] for k in ("paths", "rays", "truncated_paths", "nonfinite_samples")}
    return Image(val.reshape(h, w), sig.reshape(h, w), spp, out["time_s"], wall, extra, cpu_s=cpu)


def save_png(path: Path, images: list[np.ndarray], scale: int = 2) -> None:
    """Grey 8-bit PNG of images side by side, one white point (the 99th
    percentile of the first), sRGB curve, each pixel repeated `scale` times."""
    import zlib

    white = np.percentile(images[0][images[0] > 0], 99) if (images[0] > 0).any() else 1.0
    row = np.concatenate([np.clip(im / white, 0, 1) for im in images], axis=1)
    srgb = np.where(row <= 0.0031308, 12.92 * row, 1.055 * row ** (1 / 2.4) - 0.055)
    px = np.round(255 * srgb).astype(np.uint8).repeat(scale, 0).repeat(scale, 1)
    h, w = px.shape
    raw = b"".join(b"\x00" + px[j].tobytes() for j in range(h))

    def chunk(tag, data):
        c = tag + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


# --------------------------------------------------------------------------
# Errors


def image_error(x: Image, ref: Image) -> dict:
    """As src/bench.rs: RMSE with the reference's variance removed, relative
    to the reference's mean pixel; the per-pixel relative error; the bias of
    the image mean in standard errors; efficiencies 1/(rel MSE · t)."""
    r, sr = ref.value, ref.sigma if ref.sigma is not None else np.zeros_like(ref.value)
    d2 = (x.value - r) ** 2
    mse = max(d2.mean() - (sr**2).mean(), 0.0)
    rel_rmse = math.sqrt(mse) / r.mean()
    lit = r > 0
    prel = math.sqrt(max(((d2 - sr**2)[lit] / r[lit] ** 2).mean(), 0.0))
    sx2 = (x.sigma**2).sum() if x.sigma is not None else 0.0
    bias_z = (x.value.sum() - r.sum()) / math.sqrt(sx2 + (sr**2).sum()) if sx2 + (sr**2).sum() > 0 else 0.0
    return {
        "rel_rmse": rel_rmse,
        "pixel_rel_error": prel,
        "efficiency": 1.0 / (rel_rmse**2 * x.time_s) if rel_rmse > 0 else math.inf,
        "cpu_efficiency": 1.0 / (rel_rmse**2 * x.cpu_s) if rel_rmse > 0 else math.inf,
        "pixel_efficiency": 1.0 / (prel**2 * x.time_s) if prel > 0 else math.inf,
        "pixel_cpu_efficiency": 1.0 / (prel**2 * x.cpu_s) if prel > 0 else math.inf,
        "rel_var_per_sample": rel_rmse**2 * x.spp,
        "bias_rel": x.value.mean() / r.mean() - 1,
        "bias_z": bias_z,
        "own_rel_sigma": math.sqrt((x.sigma**2).mean()) / r.mean() if x.sigma is not None else math.nan,
    }


# --------------------------------------------------------------------------
# Test scenes for the checks


def handedness_scene(cam: dict) -> dict:
    """Two front-facing emitters, nothing else: a large one (L = 1) in the
    upper-left quadrant of the view and a small one (L = 0.5) in the upper
    right. A left-right or up-down flip or a transpose moves them."""
    pos, fwd, right, up = camera_frame(cam)
    w, h = cam["resolution"]
    dist = 2.0
    hw = dist * math.tan(math.radians(cam["fov_deg"]) / 2)
    hh = hw * h / w

    def patch(name, x, y, s, radiance):
        c = pos + dist * fwd + x * hw * right + y * hh * up
        # u × v = right × up = −forward: the front faces the camera.
        return {
            "name": name,
            "type": "rectangle",
            "center": c.tolist(),
            "u": (s * hw * right).tolist(),
            "v": (s * hw * up).tolist(),
            "material": "black",
            "emission": {"radiance": radiance},
        }

    return {
        "materials": {"black": {"type": "diffuse", "reflectance": 0.0}},
        "shapes": [patch("big", -0.5, 0.5, 0.25, 1.0), patch("small", 0.55, 0.4, 0.1, 0.5)],
    }


def is_lamp(shape: dict, scene: dict) -> bool:
    """An emitter of black material (a lamp lying on a wall)."""
    em = shape.get("emission", {}).get("radiance", 0)
    return em > 0 and scene["materials"][shape["material"]].get("reflectance", 1) == 0


def furnace_scene(scene: dict, radiance: float, white: bool) -> dict:
    """black: every reflectance 0, every surface emits L (front).
    white: lamps removed, every surface keeps ρ and emits L(1 − ρ) in a
    uniform environment of L. Either way every pixel must read L (if the
    camera sees only fronts)."""
    s = copy.deepcopy(scene)
    if white:
        s["shapes"] = [sh for sh in s["shapes"] if not is_lamp(sh, scene)]
    else:
        s["materials"] = {k: {"type": "diffuse", "reflectance": 0.0} for k in s["materials"]}
    for sh in s["shapes"]:
        rho = s["materials"][sh["material"]]["reflectance"]
        sh["emission"] = {"radiance": radiance * (1 - rho) if white else radiance}
        sh.pop("two_sided", None)
    s["lights"] = [{"type": "environment", "radiance": radiance}] if white else []
    return s


# --------------------------------------------------------------------------
# Commands


def common_setup(a):
    scene = load_json(Path(a.scene))
    cam = find_camera(load_json(Path(a.sensors)), a.camera)
    if a.resolution:
        cam["resolution"] = [a.resolution, a.resolution]
    variant = init_mitsuba(a.variant, a.threads)
    cache = Path(a.cache)
    cache.mkdir(parents=True, exist_ok=True)
    return scene, cam, variant, cache


def path_integrator(max_depth: int = -1, rr_depth: int = 5) -> dict:
    return {"type": "path", "max_depth": max_depth, "rr_depth": rr_depth, "hide_emitters": False}


def cmd_check(a) -> int:
    scene, cam, variant, cache = common_setup(a)
    binary = radsense_binary(a.radsense_bin)
    ok = True
    with tempfile.TemporaryDirectory() as td:
        wd = Path(td)
        # 1. pixel order and handedness
        hs = handedness_scene(cam)
        ms = mi.load_dict(mitsuba_scene_dict(hs, cam, cache, path_integrator()))
        m = mitsuba_batches(ms, 4, 16, 1)
        r = radsense_run(binary, hs, cam, wd, ["--spp", "64", "--threads", str(a.threads)])
        h, w = m.value.shape
        for name, img in (("mitsuba", m.value), ("radsense", r.value)):
            big = np.argwhere(img > 0.75)
            small = np.argwhere((img > 0.3) & (img < 0.7))
            (by, bx), (sy, sx) = big.mean(0), small.mean(0)
            good = by < h / 2 and bx < w / 2 and sy < h / 2 and sx > w / 2
            ok &= good
            print(
                f"handedness {name:8}: L=1 patch centred at (col {bx:.1f}, row {by:.1f}), "
                f"L=0.5 patch at (col {sx:.1f}, row {sy:.1f}) of {w}x{h}: "
                f"{'upper-left and upper-right as placed' if good else 'WRONG'}"
            )
        if a.png_dir:
            save_png(Path(a.png_dir) / "handedness.png", [m.value, r.value])
        good, msg = agree(m, r)
        ok &= good
        print(f"handedness: Mitsuba vs radsense pixel by pixel: {msg}: {'ok' if good else 'FAIL'}")
        # 2. furnaces
        L = 1.0
        for white in (False, True):
            fs = furnace_scene(scene, L, white)
            ms = mi.load_dict(mitsuba_scene_dict(fs, cam, cache, path_integrator()))
            mb = mitsuba_batches(ms, max(a.furnace_spp // 32, 1), 32, 100)
            rr = radsense_run(binary, fs, cam, wd, ["--spp", str(a.furnace_spp), "--threads", str(a.threads)])
            if a.png_dir:
                save_png(Path(a.png_dir) / f"furnace_{'white' if white else 'black'}.png", [mb.value, rr.value])
            label = "white (ρ kept, emission L(1-ρ), environment L)" if white else "black (ρ = 0, emission L)"
            flat = Image(np.full_like(mb.value, L), np.zeros_like(mb.value), 0, 0, 0)
            for name, img in (("mitsuba", mb), ("radsense", rr)):
                good, msg = agree(img, flat)
                ok &= good
                print(f"furnace {label:48} {name:8}: {msg}: {'ok' if good else 'FAIL'}")
    print("all checks passed" if ok else "SOME CHECKS FAILED")
    return 0 if ok else 1


def agree(x: Image, y: Image, block: int = 16) -> tuple[bool, str]:
    """Do two images agree within their error bars? Tested on the image
    mean and on block means (block × block pixels), which tolerate the rare
    large splats of light tracing into a camera (a pixel that no splat
    reached in any replicate has σ ≈ 0 and reads a little low)."""
    d = x.value - y.value
    var = x.sigma**2 + y.sigma**2
    z_all = d.sum() / math.sqrt(var.sum()) if var.sum() > 0 else (0.0 if np.abs(d).max() < 1e-6 else math.inf)
    h, w = d.shape
    hb, wb = h // block, w // block
    db = d[: hb * block, : wb * block].reshape(hb, block, wb, block).sum(axis=(1, 3))
    vb = var[: hb * block, : wb * block].reshape(hb, block, wb, block).sum(axis=(1, 3))
    zb = np.where(vb > 0, db / np.sqrt(np.maximum(vb, 1e-300)), np.where(np.abs(db) < 1e-6, 0, np.inf))
    rel = abs(x.value.mean() / y.value.mean() - 1)
    good = abs(z_all) < 4 and np.abs(zb).max() < 4.5 and rel < 0.01
    msg = (
        f"means {x.value.mean():.5f} vs {y.value.mean():.5f} ({z_all:+.2f}σ), "
        f"worst {block}x{block} block {np.abs(zb).max():.2f}σ, median pixel |Δ| {np.median(np.abs(d)):.1e}"
    )
    return good, msg


def reference_image(a, scene: dict, cam: dict, cache: Path, variant: str) -> Image:
    """The cached long Mitsuba path reference (independent sampler, box
    filter), with a per-pixel standard error from its batches."""
    key = f"{Path(a.scene).stem}_{cam['resolution'][0]}x{cam['resolution'][1]}_{variant}_{a.reference_spp}spp"
    f = cache / f"reference_{key}.npz"
    if f.exists():
        z = np.load(f)
        return Image(z["value"], z["sigma"], int(z["spp"]), float(z["time_s"]), float(z["time_s"]))
    print(f"rendering the reference ({a.reference_spp} spp, {variant}) into {f} ...", flush=True)
    ms = mi.load_dict(mitsuba_scene_dict(scene, cam, cache, path_integrator()))
    batch = min(256, a.reference_spp)
    img = mitsuba_batches(ms, batch, a.reference_spp // batch, 1_000_000, progress=True)
    np.savez(f, value=img.value, sigma=img.sigma, spp=img.spp, time_s=img.time_s)
    print(f"reference: {img.spp} spp in {img.time_s:.0f} s", flush=True)
    return img


def cmd_reference(a) -> int:
    scene, cam, variant, cache = common_setup(a)
    ref = reference_image(a, scene, cam, cache, variant)
    rs = math.sqrt((ref.sigma**2).mean()) / ref.value.mean()
    print(f"reference {ref.spp} spp: mean pixel {ref.value.mean():.5f}, own relative σ (RMS/mean) {rs:.2e}")
    return 0


@dataclass
class Contender:
    label: str
    kind: str  # "mitsuba" or "radsense"
    args: list[str] = field(default_factory=list)  # radsense options
    env: dict = field(default_factory=dict)  # radsense environment
    integrator: dict = field(default_factory=dict)  # mitsuba
    sampler: str = "independent"
    binary: str | None = None  # radsense binary of this contender (RADSENSE_BIN=...)


def parse_radsense_spec(spec: str) -> Contender:
    """'LABEL: --estimator path --sampler independent RADSENSE_RR_START=5'; the
    token RADSENSE_BIN=PATH runs another build for this contender (old
    against new in one interleaved run)."""
    label, _, rest = spec.partition(":")
    args, env = [], {}
    for tok in shlex.split(rest):
        k, eq, v = tok.partition("=")
        if eq and k.isupper():
            env[k] = v
        else:
            args.append(tok)
    binary = env.pop("RADSENSE_BIN", None)
    return Contender(label.strip(), "radsense", args=args, env=env, binary=binary)


def parse_mitsuba_spec(spec: str) -> Contender:
    """'LABEL: max_depth=-1 rr_depth=5 sampler=independent'."""
    label, _, rest = spec.partition(":")
    kv = dict(t.split("=", 1) for t in shlex.split(rest))
    sampler = kv.pop("sampler", "independent")
    integ = path_integrator(int(kv.pop("max_depth", -1)), int(kv.pop("rr_depth", 5)))
    if kv:
        raise SystemExit(f"unknown Mitsuba options {kv}")
    return Contender(label.strip(), "mitsuba", integrator=integ, sampler=sampler)


def cmd_compare(a) -> int:
    scene, cam, variant, cache = common_setup(a)
    binary = radsense_binary(a.radsense_bin)
    ref = reference_image(a, scene, cam, cache, variant)
    w, h = cam["resolution"]
    contenders = [parse_mitsuba_spec(s) for s in (a.mitsuba or ["mitsuba path: max_depth=-1 rr_depth=5"])]
    contenders += [
        parse_radsense_spec(s)
        for s in (a.radsense or ["radsense bdpt: --estimator bdpt", "radsense path: --estimator path"])
    ]
    scenes = {}
    for c in contenders:
        if c.kind == "mitsuba":
            ms = mi.load_dict(mitsuba_scene_dict(scene, cam, cache, c.integrator, c.sampler))
            mitsuba_render(ms, a.chunk_spp, 0)  # JIT compilation outside the timing
            scenes[c.label] = ms
    print(
        f"# {Path(a.scene).name} {w}x{h}, {a.threads} threads, "
        f"{f'{a.spp} spp' if a.spp else f'{a.time} s'} each, {a.repeats} rounds interleaved; "
        f"Mitsuba {mi.__version__} {variant}; reference {ref.spp} spp "
        f"(own relative σ {math.sqrt((ref.sigma**2).mean()) / ref.value.mean():.2e})",
        flush=True,
    )
    rows: dict[str, list] = {c.label: [] for c in contenders}
    seed = 1
    with tempfile.TemporaryDirectory() as td:
        for rep in range(a.repeats):
            for c in contenders:
                seed += 1
                load = os.getloadavg()[0]
                if c.kind == "mitsuba":
                    chunks = max(a.spp // a.chunk_spp, 2) if a.spp else None
                    img = mitsuba_equal_time(scenes[c.label], a.time, a.chunk_spp, seed * 10_000, chunks)
                else:
                    stop = ["--spp", str(a.spp)] if a.spp else ["--time", str(a.time)]
                    args = [*stop, "--threads", str(a.threads), "--seed", str(seed), *c.args]
                    img = radsense_run(Path(c.binary) if c.binary else binary, scene, cam, Path(td), args, c.env)
                e = image_error(img, ref)
                sps = img.spp * w * h / img.time_s
                rows[c.label].append((sps, e, img, load))
                print(
                    f"round {rep + 1} {c.label:28} {img.spp:6d} spp in {img.time_s:6.2f} s (wall {img.wall_s:6.2f}): "
                    f"{sps:.3e} samples/s, rel RMSE {e['rel_rmse']:.3e} (own σ {e['own_rel_sigma']:.3e}), "
                    f"rel var/sample {e['rel_var_per_sample']:.3f}, efficiency {e['efficiency']:.3e} /s, "
                f"CPU {img.cpu_s:.1f} s ({img.spp * w * h / img.cpu_s:.2e} samples per CPU-s), "
                    f"pixel rel err {e['pixel_rel_error']:.3e}, bias {e['bias_rel']:+.1e} ({e['bias_z']:+.1f}σ), "
                    f"load {load:.1f}",
                    flush=True,
                )
    base = rows[contenders[0].label]
    base_eff = np.median([r[1]["efficiency"] for r in base])
    base_peff = np.median([r[1]["pixel_efficiency"] for r in base])
    base_ceff = np.median([r[1]["cpu_efficiency"] for r in base])
    base_pceff = np.median([r[1]["pixel_cpu_efficiency"] for r in base])
    base_sps = np.median([r[0] for r in base])

    def med(v):
        v = np.asarray(v)
        return f"{np.median(v):.3g} ({v.min():.3g}–{v.max():.3g})"

    print()
    print(f"medians (ranges) of {a.repeats} rounds; efficiency = 1/(rel MSE · t), relative to {contenders[0].label}")
    print(
        "| renderer | samples/s | relative RMSE | rel. variance per sample | time per sample [ns] | efficiency vs "
        f"{contenders[0].label} | per-pixel rel. error | its efficiency ratio | samples per CPU-s | efficiency per CPU-s vs "
        f"{contenders[0].label} | per-pixel efficiency per CPU-s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for c in contenders:
        rs = rows[c.label]
        sps = [r[0] for r in rs]
        print(
            f"| {c.label} | {med(sps)} | {med([100 * r[1]['rel_rmse'] for r in rs])} % | "
            f"{med([r[1]['rel_var_per_sample'] for r in rs])} | {med([1e9 / s for s in sps])} | "
            f"**{med([r[1]['efficiency'] / base_eff for r in rs])}** | {med([100 * r[1]['pixel_rel_error'] for r in rs])} % | "
            f"{med([r[1]['pixel_efficiency'] / base_peff for r in rs])} | "
            f"{med([r[2].spp * w * h / r[2].cpu_s for r in rs])} | {med([r[1]['cpu_efficiency'] / base_ceff for r in rs])} | "
            f"{med([r[1]['pixel_cpu_efficiency'] / base_pceff for r in rs])} |"
        )
    loads = [r[3] for rs in rows.values() for r in rs]
    print(f"\nload average (1 min) at the starts: {min(loads):.1f}–{max(loads):.1f}; "
          f"Mitsuba median {base_sps:.3e} samples/s")
    if a.json:
        Path(a.json).write_text(
            json.dumps(
                {
                    label: [
                        {"samples_per_s": s, "load": ld, "spp": img.spp, "time_s": img.time_s, "cpu_s": img.cpu_s, **e}
                        for s, e, img, ld in rs
                    ]
                    for label, rs in rows.items()
                },
                indent=1,
            )
        )
    return 0


# --------------------------------------------------------------------------
# pbrt-v3 (for rs_pbrt's throughput only)


def pbrt_v3_scene(scene: dict, cam: dict, spp: int, max_depth: int, sampler: str = "random") -> str:
    """The scene in pbrt-v3's format: every shape a trianglemesh (disks as
    64-gons), spheres as spheres; pbrt's triangle normal (p0 − p2) × (p1 − p2)
    is radsense's front. pbrt is left-handed: `Scale -1 1 1` before LookAt
    keeps image-right = forward × up. pbrt's fov is along the shorter axis."""
    w, h = cam["resolution"]
    pos, fwd, _, up = camera_frame(cam)
    tx = math.tan(math.radians(cam["fov_deg"]) / 2)
    fov = cam["fov_deg"] if w <= h else math.degrees(2 * math.atan(tx * h / w))
    f = lambda v: " ".join(f"{x:.9g}" for x in v)  # noqa: E731
    out = [
        "Scale -1 1 1",
        f"LookAt {f(pos)}  {f(pos + fwd)}  {f(up)}",
        f'Camera "perspective" "float fov" [ {fov:.9g} ]',
        f'Sampler "{sampler}" "integer pixelsamples" [ {spp} ]',
        f'Integrator "bdpt" "integer maxdepth" [ {max_depth} ]',
        f'Film "image" "integer xresolution" [ {w} ] "integer yresolution" [ {h} ] "string filename" "pbrt.exr"',
        'PixelFilter "box"',
        "WorldBegin",
    ]
    for sh in scene["shapes"]:
        mat = scene["materials"][sh["material"]]
        if mat["type"] != "diffuse":
            raise SystemExit("pbrt export: diffuse materials only")
        out.append("AttributeBegin")
        em = sh.get("emission", {}).get("radiance", 0)
        if em > 0:
            two = "true" if sh.get("two_sided") else "false"
            out.append(f'AreaLightSource "diffuse" "rgb L" [ {em} {em} {em} ] "bool twosided" [ "{two}" ]')
        rho = mat["reflectance"]
        out.append(f'Material "matte" "rgb Kd" [ {rho} {rho} {rho} ] "float sigma" [ 0 ]')
        kind = sh["type"]
        if kind == "sphere":
            out.append(f"Translate {f(sh['center'])}")
            out.append(f'Shape "sphere" "float radius" [ {sh["radius"]} ]')
        else:
            if kind == "rectangle":
                c, u, v = (np.asarray(sh[k], float) for k in ("center", "u", "v"))
                pts = [c - u - v, c + u - v, c + u + v, c - u + v]
                idx = [[0, 1, 2], [0, 2, 3]]
            elif kind == "disk":
                n = normalize(sh["normal"])
                t, b = orthonormal_basis(n)
                c, r = np.asarray(sh["center"], float), float(sh["radius"])
                pts = [c] + [c + r * (math.cos(a) * t + math.sin(a) * b) for a in np.linspace(0, 2 * math.pi, 65)[:-1]]
                idx = [[0, 1 + i, 1 + (i + 1) % 64] for i in range(64)]
            elif kind == "triangles":
                pts, idx = sh["positions"], sh["indices"]
            else:
                raise SystemExit(f"pbrt export: shape {kind} not converted")
            P = " ".join(f(p) for p in pts)
            I = " ".join(str(i) for t in idx for i in t)
            out.append(f'Shape "trianglemesh" "integer indices" [ {I} ] "point P" [ {P} ]')
        out.append("AttributeEnd")
    out.append("WorldEnd")
    return "\n".join(out) + "\n"


def cmd_pbrt(a) -> int:
    scene = load_json(Path(a.scene))
    cam = find_camera(load_json(Path(a.sensors)), a.camera)
    if a.resolution:
        cam["resolution"] = [a.resolution, a.resolution]
    Path(a.output).write_text(pbrt_v3_scene(scene, cam, a.spp, a.max_depth, a.sampler))
    print(f"wrote {a.output}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)

    def common(sp):
        sp.add_argument("--scene", default=str(REPO / "scenes/cornell_closed.json"), help="radsense scene file")
        sp.add_argument("--sensors", default=str(REPO / "sensors/cornell_closed.json"), help="radsense sensor file")
        sp.add_argument("--camera", help="name of the thin_lens sensor (default: the first)")
        sp.add_argument("--resolution", type=int, help="override the camera's resolution (square)")
        sp.add_argument("--variant", default="llvm_ad_mono", help="Mitsuba variant (falls back to scalar_rgb without LLVM)")
        sp.add_argument("--threads", type=int, default=2, help="threads for both renderers")
        sp.add_argument("--cache", default=str(HERE / "cache"), help="directory for the reference and meshes")
        sp.add_argument("--radsense-bin", help="radsense binary (default target/release/radsense)")
        sp.add_argument("--reference-spp", type=int, default=65536, help="spp of the Mitsuba path reference")

    sc = sub.add_parser("check", help="pixel order, handedness and furnace checks of the conversion")
    common(sc)
    sc.add_argument("--furnace-spp", type=int, default=512, help="samples per pixel of the furnace renders")
    sc.add_argument("--png-dir", help="write Mitsuba | radsense images of each check as PNG here")
    sc.set_defaults(fn=cmd_check)

    sr = sub.add_parser("reference", help="render (or load) the cached Mitsuba reference")
    common(sr)
    sr.set_defaults(fn=cmd_reference)

    sq = sub.add_parser("compare", help="interleaved equal-time runs against the reference")
    common(sq)
    sq.add_argument("--time", type=float, default=10.0, help="time budget per run [s]")
    sq.add_argument(
        "--spp",
        type=int,
        help="instead of --time: a fixed number of samples per pixel for every contender (variance per sample "
        "and time per sample at equal spp; on a loaded machine compare the CPU-time columns)",
    )
    sq.add_argument("--repeats", type=int, default=3, help="rounds of all contenders, interleaved")
    sq.add_argument("--chunk-spp", type=int, default=64, help="spp per Mitsuba render call")
    sq.add_argument(
        "--mitsuba",
        action="append",
        help="a Mitsuba contender 'LABEL: max_depth=-1 rr_depth=5 sampler=independent' (repeatable; "
        "the first contender is the baseline of the efficiency ratios)",
    )
    sq.add_argument(
        "--radsense",
        action="append",
        help="a radsense contender 'LABEL: radsense options and ENV=value settings' (repeatable), "
        "e.g. 'path rr5: --estimator path RADSENSE_RR_START=5'",
    )
    sq.add_argument("--json", help="also write every run's numbers to this file")
    sq.set_defaults(fn=cmd_compare)

    sp = sub.add_parser("pbrt", help="write the scene in pbrt-v3 format (for rs_pbrt's BDPT throughput)")
    sp.add_argument("--scene", default=str(REPO / "scenes/cornell_closed.json"), help="radsense scene file")
    sp.add_argument("--sensors", default=str(REPO / "sensors/cornell_closed.json"), help="radsense sensor file")
    sp.add_argument("--camera", help="name of the thin_lens sensor (default: the first)")
    sp.add_argument("--resolution", type=int, help="override the camera's resolution (square)")
    sp.add_argument("--spp", type=int, default=64, help="pixel samples")
    sp.add_argument("--max-depth", type=int, default=5, help="BDPT maximum depth")
    sp.add_argument("--sampler", default="random", help="pbrt sampler (random, sobol, ...)")
    sp.add_argument("-o", "--output", default="scene.pbrt", help="output file")
    sp.set_defaults(fn=cmd_pbrt)

    a = p.parse_args(argv)
    return a.fn(a)


if __name__ == "__main__":
    sys.exit(main())
