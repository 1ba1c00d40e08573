"""An independent flange-scan simulator, for checking flangecal on scans its own simulator
(`flangecal simulate`) did not make: none of its code, sensor model or ray grid is shared.

Sphere tracing of a signed distance field of an ISO 9409-1 flange (default the 50 mm pitch: a
revolved profile with a rounded or chamfered rim, a blind 3.5 mm centring recess with its bottom,
four tapped M6 bolt holes showing their 5 mm bore, the 6 mm pin hole, a wrist behind), seen by a
pinhole camera at the origin looking along +z with radial distortion; depth noise along the ray
growing with range, sigma0 * (z / 700 mm)^2, by default with no incidence term and no incidence
limit (`incid` adds both); 2 x 2 sub-rays
per pixel: where they straddle a depth jump a pixel is mixed (the sub-rays' mean range) with
probability `mixed`, or pulled `lip` mm towards the camera (a structured-light edge artefact);
a face-only export keeps the points within 1 mm of the true face plane.

usage: python3 tools/raytrace_sim.py OUTDIR SEED N [key=value ...]   (needs numpy)
keys: spacing (mm at 700 mm, default 0.12), noise (sigma0, mm, 0.015), tilt (most degrees
between the face normal and the line of sight, 20), round (mm), chamfer (mm), mixed (share of
jump pixels mixed), lip (mm), faceonly (0/1), k1 (distortion, per (0.1 rad)^2), dist (mm, 700),
shuffle (0/1), drop (share of random dropouts), sub (sub-rays per pixel side, 2), size (the
flange's pitch diameter, mm: 31.5, 40, 50, 63, 80, 100 or 125; default 50), incid (degrees; 0 =
off: where set, points seen at a larger angle of incidence are lost and the noise grows as
1 / cos of the incidence angle), smooth (pixels: the range image smoothed by a Gaussian of that
width over the pixels that returned a range, blind to depth jumps, as scanner software may do;
0 = off).
Writes OUTDIR/p01.ply ... (binary, float64, mm) and OUTDIR/truth.json: per position the TCP
(`tcp_scanner`, mm) and face normal (`normal_scanner`) in the camera frame. About 15 s per
0.12 mm scan.
"""
import sys, os, json, math
import numpy as np

# ISO 9409-1, by pitch diameter: outer diameter, centring diameter, centring depth, bolt count,
# thread (the bore shown is its tap drill: the thread less its coarse pitch), pin diameter
SIZES = {31.5: (40.0, 20.0, 2.5, 4, 5.0, 5.0), 40.0: (50.0, 25.0, 3.0, 4, 6.0, 6.0),
         50.0: (63.0, 31.5, 3.5, 4, 6.0, 6.0), 63.0: (80.0, 40.0, 4.0, 6, 6.0, 6.0),
         80.0: (100.0, 50.0, 5.0, 6, 8.0, 8.0), 100.0: (125.0, 63.0, 6.0, 6, 8.0, 8.0),
         125.0: (160.0, 80.0, 6.0, 6, 10.0, 10.0)}
COARSE_PITCH = {5.0: 0.8, 6.0: 1.0, 8.0: 1.25, 10.0: 1.5}
R_OUT, R_H, D_H, H = 31.5, 15.75, 3.5, 10.0
PITCH_R, BOLT_R, BOLT_D, PIN_R, PIN_D, BOLTS = 25.0, 2.5, 9.0, 3.0, 6.0, 4


def set_size(pitch):
    """Sets the flange geometry to the ISO 9409-1 row of this pitch diameter (mm)."""
    global R_OUT, R_H, D_H, PITCH_R, BOLT_R, BOLT_D, PIN_R, PIN_D, BOLTS
    outer, centring, depth, bolts, thread, pin = SIZES[pitch]
    R_OUT, R_H, D_H, PITCH_R, BOLTS = outer / 2, centring / 2, depth, pitch / 2, bolts
    BOLT_R, BOLT_D = (thread - COARSE_PITCH[thread]) / 2, 1.5 * thread
    PIN_R, PIN_D = pin / 2, pin


def sdf_flange(p, rnd, chf):
    """Signed distance (mm, conservative) in the flange frame: face z=0, material below."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    rho = np.hypot(x, y)
    slab = np.maximum(np.maximum(rho - R_OUT, z), -H - z)
    # rim quadrant {rho >= R_H, z <= 0}, local coords u = rho - R_H, v = z
    u, v = rho - R_H, z
    r = rnd
    uu, vv = u - r, v + r
    dx, dy = -uu, vv
    q = np.hypot(np.maximum(dx, 0), np.maximum(dy, 0)) + np.minimum(np.maximum(dx, dy), 0) - r
    if chf > 0:
        q = np.maximum(q, -(u - v - chf) / math.sqrt(2))
    body = np.maximum(slab, np.minimum(q, z + D_H))
    holes = []
    for k in range(BOLTS):
        a = math.radians(180 / BOLTS + 360 / BOLTS * k)
        d = np.hypot(x - PITCH_R * math.cos(a), y - PITCH_R * math.sin(a)) - BOLT_R
        holes.append(np.maximum(d, -BOLT_D - z))
    d = np.hypot(x - PITCH_R, y) - PIN_R
    holes.append(np.maximum(d, -PIN_D - z))
    hole = np.minimum.reduce(holes)
    body = np.maximum(body, -hole)
    wrist = np.maximum(np.hypot(x, y) - (R_OUT + 8.5), np.maximum(z + H, -H - 150 - z))
    return np.minimum(body, wrist)


def trace(orig_f, dir_f, rnd, chf, tmax):
    """Sphere tracing in the flange frame; returns t (nan where nothing is hit)."""
    n = len(dir_f)
    alive = np.ones(n, bool)
    hit = np.zeros(n, bool)
    # start near the flange: 220 mm before the ray's closest approach to the frame's origin
    oc = orig_f[None, :]
    bb = (dir_f @ (-orig_f))
    t = np.maximum(bb - 220.0, 0.0)
    for _ in range(3000):
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        p = oc + t[idx, None] * dir_f[idx]
        d = sdf_flange(p, rnd, chf)
        done = d < 1e-6
        hit[idx[done]] = True
        alive[idx[done]] = False
        t[idx[~done]] += np.maximum(d[~done], 1e-6)
        far = t > tmax
        alive &= ~far
    out = np.full(n, np.nan)
    out[hit] = t[hit]
    return out


def incidence_cos(orig_f, dir_f, t, rnd, chf):
    """|cos| of the angle between each ray and the surface normal where it hits (nan: no hit)."""
    out = np.full(len(t), np.nan)
    ok = np.isfinite(t)
    p = orig_f[None, :] + t[ok, None] * dir_f[ok]
    g = np.zeros_like(p)
    h = 1e-4
    for a in range(3):
        e = np.zeros(3); e[a] = h
        g[:, a] = (sdf_flange(p + e, rnd, chf) - sdf_flange(p - e, rnd, chf)) / (2 * h)
    g /= np.maximum(np.linalg.norm(g, axis=1), 1e-12)[:, None]
    out[ok] = np.abs(np.sum(g * dir_f[ok], 1))
    return out


def rot_from_normal(nz, roll):
    nz = nz / np.linalg.norm(nz)
    a = np.array([1.0, 0, 0]) if abs(nz[0]) < 0.9 else np.array([0, 1.0, 0])
    ex = np.cross(a, nz); ex /= np.linalg.norm(ex)
    ey = np.cross(nz, ex)
    c, s = math.cos(roll), math.sin(roll)
    ex, ey = c * ex + s * ey, -s * ex + c * ey
    return np.stack([ex, ey, nz], 1)  # columns: flange axes in camera frame


def main():
    out, seed, npos = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    kw = dict(spacing=0.12, noise=0.015, tilt=20.0, round=0.0, chamfer=0.0, mixed=0.0, lip=0.0,
              faceonly=0, k1=0.0, dist=700.0, shuffle=0, drop=0.0, sub=2, size=50.0, incid=0.0,
              smooth=0.0)
    for a in sys.argv[4:]:
        k, v = a.split("=")
        kw[k] = float(v)
    set_size(kw["size"])
    rng = np.random.default_rng(seed)
    os.makedirs(out, exist_ok=True)
    truth = []
    f = kw["dist"] / kw["spacing"]  # focal length in pixels: one pixel = spacing at dist
    for i in range(npos):
        T = np.array([rng.uniform(-60, 60), rng.uniform(-60, 60), kw["dist"] + rng.uniform(-40, 40)])
        # face normal towards the camera, tilted up to `tilt` from the line of sight
        los = -T / np.linalg.norm(T)
        tl = math.radians(kw["tilt"]) * math.sqrt(rng.uniform(0, 1))
        az = rng.uniform(0, 2 * math.pi)
        Rl = rot_from_normal(los, 0.0)
        nz = Rl @ np.array([math.sin(tl) * math.cos(az), math.sin(tl) * math.sin(az), math.cos(tl)])
        Rf = rot_from_normal(nz, rng.uniform(0, 2 * math.pi))
        # pixels covering the flange: project its bounding sphere
        cx, cy = f * T[0] / T[2], f * T[1] / T[2]
        half = f * (R_OUT + 13.5) / T[2]
        us = np.arange(math.floor(cx - half), math.ceil(cx + half)) + 0.5
        vs = np.arange(math.floor(cy - half), math.ceil(cy + half)) + 0.5
        U, V = np.meshgrid(us, vs)
        sub = int(kw["sub"])
        offs = [((a + 0.5) / sub - 0.5, (b + 0.5) / sub - 0.5) for a in range(sub) for b in range(sub)]
        def rays(du, dv):
            xn, yn = (U + du) / f, (V + dv) / f
            r2 = xn * xn + yn * yn
            s = 1 + kw["k1"] * r2 * 0.01  # k1 per (0.1 rad)^2
            d = np.stack([xn * s, yn * s, np.ones_like(xn)], -1).reshape(-1, 3)
            return d / np.linalg.norm(d, axis=1)[:, None]
        orig_f = Rf.T @ (-T)
        ts = []
        for du, dv in [(0.0, 0.0)] + offs:
            d = rays(du, dv)
            ts.append(trace(orig_f, d @ Rf, kw["round"], kw["chamfer"], 2000.0))
        d0 = rays(0.0, 0.0)
        t0 = ts[0]
        tsub = np.stack(ts[1:], 1)
        valid = np.isfinite(t0)
        depth_along = t0.copy()
        # depth jump pixels: sub-ray ranges differ by more than 0.5 mm (or some miss)
        with np.errstate(invalid="ignore"):
            spread = np.nanmax(tsub, 1) - np.nanmin(tsub, 1)
        miss = np.isnan(tsub).any(1) & np.isfinite(tsub).any(1)
        jump = (spread > 0.5) | miss
        mixed = jump & (rng.uniform(size=len(t0)) < kw["mixed"])
        with np.errstate(invalid="ignore"):
            mean_t = np.nanmean(tsub, 1)
        depth_along[mixed] = mean_t[mixed]
        valid |= mixed & np.isfinite(mean_t)
        # lip: face pixels at a jump pulled towards the camera
        if kw["lip"] > 0:
            lipm = jump & ~mixed & np.isfinite(t0)
            # only the nearer-surface pixels (their range is the smaller of the sub-ranges)
            with np.errstate(invalid="ignore"):
                near = t0 <= np.nanmin(tsub, 1) + 0.5
            lipm &= near
            depth_along[lipm] -= kw["lip"]
        zc = (d0[:, 2] * depth_along)
        sig = kw["noise"] * (np.nan_to_num(zc, nan=kw["dist"]) / 700.0) ** 2
        if kw["incid"] > 0:
            cos_i = incidence_cos(orig_f, d0 @ Rf, t0, kw["round"], kw["chamfer"])
            seen = np.isfinite(t0) & (cos_i >= math.cos(math.radians(kw["incid"])))
            valid &= seen | mixed
            sig = sig / np.maximum(np.nan_to_num(cos_i, nan=1.0), 0.05)
        depth_along = depth_along + rng.normal(size=len(t0)) * sig
        if kw["smooth"] > 0:
            # the scanner software's smoothing of the range image: a Gaussian of `smooth`
            # pixels over the pixels that returned a range, blind to depth jumps
            sg = kw["smooth"]
            k = np.exp(-0.5 * (np.arange(-math.ceil(3 * sg), math.ceil(3 * sg) + 1) / sg) ** 2)
            def blur(a):
                a = np.apply_along_axis(lambda x: np.convolve(x, k, mode="same"), 0, a)
                return np.apply_along_axis(lambda x: np.convolve(x, k, mode="same"), 1, a)
            ok = valid & np.isfinite(depth_along)
            num = blur(np.where(ok, depth_along, 0.0).reshape(U.shape)).ravel()
            den = blur(ok.astype(float).reshape(U.shape)).ravel()
            depth_along = np.where(ok, num / np.maximum(den, 1e-12), depth_along)
        if kw["drop"] > 0:
            valid &= rng.uniform(size=len(t0)) >= kw["drop"]
        P = d0[valid] * depth_along[valid][:, None]
        if kw["faceonly"]:
            dz = (P - T) @ Rf[:, 2]
            P = P[np.abs(dz) <= 1.0]
        if kw["shuffle"]:
            P = P[rng.permutation(len(P))]
        name = f"p{i + 1:02d}.ply"
        with open(os.path.join(out, name), "wb") as fh:
            fh.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {len(P)}\nproperty double x\nproperty double y\nproperty double z\nend_header\n".encode())
            fh.write(P.astype("<f8").tobytes())
        truth.append(dict(name=name[:-4], cloud=name, tcp_scanner=T.tolist(), normal_scanner=Rf[:, 2].tolist(), points=len(P)))
        print(name, len(P), flush=True)
    json.dump(dict(generator="tools/raytrace_sim.py", flange="ISO 9409-1-%g-%d-M%g" % (kw["size"], BOLTS, SIZES[kw["size"]][4]), params=kw, seed=seed, positions=truth), open(os.path.join(out, "truth.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
