#!/usr/bin/env python3
"""Absolute trajectory error of a TUM trajectory against a TUM ground truth (python3 stdlib only).

    ate.py ESTIMATE.txt GROUND_TRUTH.txt [--align none|se3|sim3|all] [--first-frame]
    ate.py ESTIMATE.txt mav0/state_groundtruth_estimate0/data.csv --T-BS mav0/cam0/sensor.yaml

The ground truth may also be EuRoC's state_groundtruth_estimate0/data.csv (found by its commas:
`timestamp_ns, p_RS_R xyz, q_RS_R wxyz, ...`, the body B in the world), turned into the camera's
poses X_WC = X_WB T_BS with the T_BS of cam0's sensor.yaml (--T-BS; identity without it).

Both files hold `t tx ty tz qx qy qz qw` lines ('#' comments). Poses are matched by time stamp
(nearest within 1 ms). Alignments:
  none  the estimate is in the first camera's frame (vbic map's map frame M): compared with
        X_WC0^-1 X_WC of the ground truth, no fitting (needs the ground truth's first pose to be
        the estimate's first pose, as for vbic map);
  se3   rotation and translation fitted (Horn / Umeyama without scale);
  sim3  with scale as well (for a monocular or COLMAP reconstruction, whose scale is arbitrary).
Prints one line per alignment: `ate_<align>_mm <rmse> n <matched> [scale <s>]`.
"""
import math
import sys


def read_tum(path):
    out = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            v = [float(x) for x in line.split()]
            if len(v) != 8:
                raise SystemExit(f'{path}: expected 8 columns, got {len(v)}: {line}')
            out.append((v[0], v[1:4], v[4:8]))
    return out


def read_euroc_truth(path, T_BS):
    """EuRoC ground truth (body poses) as TUM camera poses: X_WC = X_WB T_BS."""
    R_BS = [row[:3] for row in T_BS[:3]]
    p_BS = [T_BS[i][3] for i in range(3)]
    out = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            v = [float(x) for x in line.split(',')]
            if len(v) < 8:
                raise SystemExit(f'{path}: expected timestamp_ns, p xyz, q wxyz, ...: {line}')
            R_WB = quat_to_matrix((v[5], v[6], v[7], v[4]))
            p_WC = [v[1 + i] + sum(R_WB[i][k] * p_BS[k] for k in range(3)) for i in range(3)]
            R_WC = [[sum(R_WB[i][k] * R_BS[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            out.append((v[0] * 1e-9, p_WC, matrix_to_quat(R_WC)))
    return out


def read_T_BS(path):
    """The T_BS `data: [...]` list of a EuRoC sensor.yaml, as a 4 x 4."""
    text = open(path).read()
    at = text.index('T_BS')
    body = text[text.index('[', at) + 1:text.index(']', at)]
    v = [float(x) for x in body.replace('\n', ' ').split(',')]
    if len(v) != 16:
        raise SystemExit(f'{path}: T_BS data needs 16 numbers, got {len(v)}')
    return [v[4 * r:4 * r + 4] for r in range(4)]


def matrix_to_quat(R):  # (x, y, z, w)
    w = math.sqrt(max(0.0, 1 + R[0][0] + R[1][1] + R[2][2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + R[0][0] - R[1][1] - R[2][2])) / 2, R[2][1] - R[1][2])
    y = math.copysign(math.sqrt(max(0.0, 1 - R[0][0] + R[1][1] - R[2][2])) / 2, R[0][2] - R[2][0])
    z = math.copysign(math.sqrt(max(0.0, 1 - R[0][0] - R[1][1] + R[2][2])) / 2, R[1][0] - R[0][1])
    return (x, y, z, w)


def quat_to_matrix(q):  # (x, y, z, w)
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def jacobi_eigen(a, sweeps=100):
    """Eigenvalues and eigenvectors (columns) of a symmetric matrix, by cyclic Jacobi rotations."""
    n = len(a)
    a = [row[:] for row in a]
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _ in range(sweeps):
        off = sum(a[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        if off < 1e-30:
            break
        for p in range(n):
            for q in range(p + 1, n):
                if abs(a[p][q]) < 1e-300:
                    continue
                theta = (a[q][q] - a[p][p]) / (2 * a[p][q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1))
                c = 1 / math.sqrt(t * t + 1)
                s = t * c
                for k in range(n):
                    akp, akq = a[k][p], a[k][q]
                    a[k][p], a[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = a[p][k], a[q][k]
                    a[p][k], a[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = v[k][p], v[k][q]
                    v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [a[i][i] for i in range(n)], v


def align(est, gt, with_scale):
    """R, t, s minimising sum |s R est + t - gt|^2 (Horn's closed form with a quaternion)."""
    n = len(est)
    me = [sum(p[i] for p in est) / n for i in range(3)]
    mg = [sum(p[i] for p in gt) / n for i in range(3)]
    e = [[p[i] - me[i] for i in range(3)] for p in est]
    g = [[p[i] - mg[i] for i in range(3)] for p in gt]
    S = [[sum(e[k][i] * g[k][j] for k in range(n)) for j in range(3)] for i in range(3)]
    (sxx, sxy, sxz), (syx, syy, syz), (szx, szy, szz) = S
    N = [[sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
         [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
         [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
         [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz]]
    vals, vecs = jacobi_eigen(N)
    k = max(range(4), key=lambda i: vals[i])
    w, x, y, z = (vecs[i][k] for i in range(4))
    R = quat_to_matrix((x, y, z, w))
    s = 1.0
    if with_scale:
        num = sum(sum(g[k2][i] * mat_vec(R, e[k2])[i] for i in range(3)) for k2 in range(n))
        den = sum(sum(c * c for c in p) for p in e)
        s = num / den
    Rme = mat_vec(R, me)
    t = [mg[i] - s * Rme[i] for i in range(3)]
    return R, t, s


def rmse(est, gt, R, t, s):
    total = 0.0
    for pe, pg in zip(est, gt):
        q = mat_vec(R, pe)
        total += sum((s * q[i] + t[i] - pg[i]) ** 2 for i in range(3))
    return math.sqrt(total / len(est))


def main(argv):
    args = [a for a in argv[1:] if not a.startswith('--')]
    mode = 'all'
    if '--align' in argv:
        mode = argv[argv.index('--align') + 1]
        args = [a for a in args if a != mode]
    T_BS = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    if '--T-BS' in argv:
        sensor = argv[argv.index('--T-BS') + 1]
        args = [a for a in args if a != sensor]
        T_BS = read_T_BS(sensor)
    if len(args) != 2:
        raise SystemExit(__doc__)
    with open(args[1]) as f:
        euroc = any(',' in line for line in f if line.strip() and not line.startswith('#'))
    est_all = read_tum(args[0])
    gt_all = read_euroc_truth(args[1], T_BS) if euroc else read_tum(args[1])
    if not est_all or not gt_all:
        raise SystemExit('empty trajectory')
    gt_times = [g[0] for g in gt_all]
    est, gt = [], []
    for t, p, q in est_all:
        j = min(range(len(gt_times)), key=lambda i: abs(gt_times[i] - t))
        if abs(gt_times[j] - t) <= 1e-3:
            est.append((p, q))
            gt.append(gt_all[j])
    if len(est) < 3:
        raise SystemExit(f'only {len(est)} poses matched by time stamp')
    gt_p = [g[1] for g in gt]
    est_p = [e[0] for e in est]
    modes = ['none', 'se3', 'sim3'] if mode == 'all' else [mode]
    for m in modes:
        if m == 'none':
            # Ground truth in the first ground-truth camera's frame: X_WC0^-1 p_WC.
            R0 = quat_to_matrix(gt_all[0][2])
            t0 = gt_all[0][1]
            R0t = transpose(R0)
            gt_c0 = [mat_vec(R0t, [p[i] - t0[i] for i in range(3)]) for p in gt_p]
            ident = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
            print(f'ate_none_mm {1e3 * rmse(est_p, gt_c0, ident, [0, 0, 0], 1.0):.3f} n {len(est)}')
        else:
            R, t, s = align(est_p, gt_p, m == 'sim3')
            extra = f' scale {s:.5f}' if m == 'sim3' else ''
            print(f'ate_{m}_mm {1e3 * rmse(est_p, gt_p, R, t, s):.3f} n {len(est)}{extra}')


if __name__ == '__main__':
    main(sys.argv)
