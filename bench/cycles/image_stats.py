"""Error and scale statistics between EXR images (exr.Image), standard library only."""

import math
from statistics import NormalDist

# mist's relMSE: (x - ref)^2 / (ref^2 + eps) averaged over pixels and channels
# (compare/comparison_metrics.cpp, kRelMseEps).
REL_MSE_EPS = 1e-2
CHANNELS = ("R", "G", "B")


def _check_sizes(a, b):
    if (a.width, a.height) != (b.width, b.height):
        raise ValueError(f"image sizes differ: {a.width}x{a.height} vs {b.width}x{b.height}")


def relmse(est, ref):
    _check_sizes(est, ref)
    total, n = 0.0, 0
    for c in CHANNELS:
        for x, r in zip(est.channels[c], ref.channels[c]):
            total += (x - r) ** 2 / (r * r + REL_MSE_EPS)
            n += 1
    return total / n


def reference_floor(ref):
    """E[relMSE] added by the reference's own noise: mean of var(ref) / (ref^2 + eps), from the
    variance-of-the-mean channels mist writes. An estimate's measured relMSE is its true
    relMSE plus about this much, so ratios of measured relMSEs lean towards 1."""
    total, n = 0.0, 0
    for c in CHANNELS:
        for r, v in zip(ref.channels[c], ref.channels["variance." + c]):
            total += v / (r * r + REL_MSE_EPS)
            n += 1
    return total / n


def block_means(img, block, plane):
    """Means of `plane` (a flat list) over block x block tiles; the last row / column of tiles
    may be smaller. Returns {(bx, by): (mean, pixel count)}."""
    sums = {}
    for y in range(img.height):
        for x in range(img.width):
            key = (x // block, y // block)
            s, n = sums.get(key, (0.0, 0))
            sums[key] = (s + plane[y * img.width + x], n + 1)
    return {k: (s / n, n) for k, (s, n) in sums.items()}


def scale_check(cycles_a, cycles_b, mist_ref, block=16, alpha=0.01, precision=1e-4):
    """Is Cycles' image (mean of two seeds a, b) the same as mist's reference, scale included?

    Per channel: the whole-image ratio sum(cycles) / sum(mist) with its standard error, and a
    Z-test of every block x block tile's mean. Cycles writes no variance, so its per-pixel
    variance of the two-seed mean is estimated from the seeds' difference d: var = d^2 / 4
    (var(a - b) = 2 s^2, var((a + b) / 2) = s^2 / 2); summed over a tile's pixels this is an
    estimate with as many degrees of freedom as pixels. mist's comes from its variance channel.
    Tiles with (nearly) no signal are skipped. Critical |Z|: Sidak over tiles and channels.
    `precision` adds (precision * tile mean)^2 to each tile's variance: where Monte Carlo noise
    vanishes (a delta light on a flat diffuse floor is noiseless) float32 arithmetic still
    differs between the renderers (measured: 2e-5 relative on the sun calibration scene, from
    the rotated sun direction). Tiles that pass only thanks to it are counted.
    """
    _check_sizes(cycles_a, mist_ref)
    _check_sizes(cycles_b, mist_ref)
    out = {"block": block, "channels": {}}
    zs = []
    for c in CHANNELS:
        a, b = cycles_a.channels[c], cycles_b.channels[c]
        m, mv = mist_ref.channels[c], mist_ref.channels["variance." + c]
        mean_c = [(x + y) / 2 for x, y in zip(a, b)]
        var_c = [(x - y) ** 2 / 4 for x, y in zip(a, b)]
        sum_c, sum_m = sum(mean_c), sum(m)
        var_sum = sum(var_c) + sum(mv)
        ratio = sum_c / sum_m if sum_m > 0 else float("nan")
        # Delta method for a ratio of sums with independent numerator and denominator.
        ratio_se = (abs(ratio) * math.sqrt(sum(var_c) / sum_c**2 + sum(mv) / sum_m**2)
                    if sum_c > 0 and sum_m > 0 else float("nan"))
        z_image = (sum_c - sum_m) / math.sqrt(var_sum) if var_sum > 0 else 0.0
        bc, bvc = block_means(mist_ref, block, mean_c), block_means(mist_ref, block, var_c)
        bm, bvm = block_means(mist_ref, block, m), block_means(mist_ref, block, mv)
        for key, (mc, n) in bc.items():
            mm = bm[key][0]
            if max(mc, mm) < 1e-6:
                continue
            v_mc = (bvc[key][0] + bvm[key][0]) / n  # Monte Carlo variance of a tile mean
            v = v_mc + (precision * max(mc, mm)) ** 2
            z_mc = abs(mc - mm) / math.sqrt(v_mc) if v_mc > 0 else float("inf")
            zs.append((abs(mc - mm) / math.sqrt(v), c, key, mc, mm, z_mc,
                       abs(mc - mm) / max(mc, mm)))
        out["channels"][c] = {"ratio": ratio, "ratio_se": ratio_se, "image_z": z_image}
    tests = len(zs) + 3
    per_test = 1 - (1 - alpha) ** (1 / tests)
    critical = NormalDist().inv_cdf(1 - per_test / 2)
    worst = max(zs, default=(0.0, None, None, 0.0, 0.0, 0.0, 0.0))
    out.update({
        "precision": precision,
        "blocks_passing_only_by_precision": sum(1 for z in zs
                                                if z[0] <= critical and z[5] > critical),
        "block_max_rel_diff": max((z[6] for z in zs), default=0.0),
        "blocks_tested": len(zs),
        "block_max_abs_z": worst[0],
        "block_worst": {"channel": worst[1], "tile": worst[2], "cycles": worst[3],
                        "mist": worst[4]},
        "blocks_over_critical": sum(1 for z in zs if z[0] > critical),
        "critical_abs_z": critical,
        "image_max_abs_z": max(abs(out["channels"][c]["image_z"]) for c in CHANNELS),
    })
    out["consistent"] = out["blocks_over_critical"] == 0 and out["image_max_abs_z"] <= critical
    return out
