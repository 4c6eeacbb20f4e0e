#!/usr/bin/env python3
"""Reference trajectory for tests/optim/nadam_test.cc (run by the test itself).

Fits a fixed 8x3 linear regression (MSE) for 50 steps with PyTorch's torch.optim.NAdam
(lr=0.002, eps=1e-7, momentum_decay=0.004) in float64 and prints, one record a line:
  x <rows> <cols> <values...>   y <n> <values...>   init <n> <w..., b>   step <t> <w..., b>
Lines starting with '#' are comments.

foreach=True on purpose: in PyTorch 1.13 the default single-tensor path computes
1 - mu_product * mu_t * mu_{t+1} where Keras has 1 - m_schedule_new * mu_{t+1} (mu_t counted
twice; fixed in pytorch/pytorch#92699, PyTorch 2.0), while the foreach path is exact. Both are
checked here against Keras 2.2.4's formulas written out in plain floats; the script exits 3 if
the foreach path ever disagrees, so the C++ test never compares against a wrong reference.
"""
import math
import sys

try:
    import torch
except ImportError as e:
    sys.stderr.write("nadam_reference.py: cannot import torch with %s (%s); install Debian's "
                     "python3-torch or point GRASPVS_PYTHON at an interpreter that has it\n"
                     % (sys.executable, e))
    sys.exit(2)

LR, BETA1, BETA2, EPS, DECAY, STEPS = 0.002, 0.9, 0.999, 1e-7, 0.004, 50
ROWS, COLS = 8, 3
X = [[math.sin(1.3 * i + 0.7 * j + 0.5) for j in range(COLS)] for i in range(ROWS)]
Y = [sum(x * w for x, w in zip(row, (1.5, -2.0, 0.5))) + 0.3 + 0.1 * math.cos(i)
     for i, row in enumerate(X)]
INIT = [0.5, -0.25, 0.75, -0.6]  # w (3), then b


def grads(p):
    """Gradient of mean((X w + b - y)^2) in plain floats."""
    r = [sum(x * w for x, w in zip(row, p[:COLS])) + p[COLS] - y for row, y in zip(X, Y)]
    g = [2.0 / ROWS * sum(r[i] * X[i][j] for i in range(ROWS)) for j in range(COLS)]
    return g + [2.0 / ROWS * sum(r)]


def keras_trajectory():
    """Keras 2.2.4 Nadam.get_updates, one scalar at a time."""
    p, m, v, m_schedule, out = list(INIT), [0.0] * 4, [0.0] * 4, 1.0, []
    for t in range(1, STEPS + 1):
        g = grads(p)
        mc_t = BETA1 * (1 - 0.5 * 0.96 ** (t * DECAY))
        mc_t1 = BETA1 * (1 - 0.5 * 0.96 ** ((t + 1) * DECAY))
        m_schedule_new = m_schedule * mc_t
        m_schedule_next = m_schedule * mc_t * mc_t1
        m_schedule = m_schedule_new
        for k in range(4):
            g_prime = g[k] / (1 - m_schedule_new)
            m[k] = BETA1 * m[k] + (1 - BETA1) * g[k]
            m_prime = m[k] / (1 - m_schedule_next)
            v[k] = BETA2 * v[k] + (1 - BETA2) * g[k] ** 2
            v_prime = v[k] / (1 - BETA2 ** t)
            m_bar = (1 - mc_t) * g_prime + mc_t1 * m_prime
            p[k] -= LR * m_bar / (math.sqrt(v_prime) + EPS)
        out.append(list(p))
    return out


def torch_trajectory(foreach):
    torch.set_default_dtype(torch.float64)  # so that NAdam's mu_product tensor is float64 too
    x, y = torch.tensor(X), torch.tensor(Y)
    w = torch.tensor(INIT[:COLS], requires_grad=True)
    b = torch.tensor(INIT[COLS:], requires_grad=True)
    opt = torch.optim.NAdam([w, b], lr=LR, betas=(BETA1, BETA2), eps=EPS,
                            momentum_decay=DECAY, foreach=foreach)
    out = []
    for _ in range(STEPS):
        opt.zero_grad()
        torch.mean((x @ w + b - y) ** 2).backward()
        opt.step()
        out.append(w.tolist() + b.tolist())
    return out


def max_diff(a, b):
    return max(abs(u - v) for ra, rb in zip(a, b) for u, v in zip(ra, rb))


def max_rel_diff(a, b):
    return max(abs(u - v) / abs(v) for ra, rb in zip(a, b) for u, v in zip(ra, rb))


def main():
    keras = keras_trajectory()
    ref = torch_trajectory(foreach=True)
    single = torch_trajectory(foreach=False)
    d_ref, d_single = max_diff(ref, keras), max_diff(single, keras)
    print("# torch %s, NAdam(lr=%g, eps=%g, momentum_decay=%g, foreach=True), float64"
          % (torch.__version__, LR, EPS, DECAY))
    print("# max |foreach - Keras formulas| = %.3g (rel %.3g)" % (d_ref, max_rel_diff(ref, keras)))
    print("# max |default single-tensor path - Keras formulas| = %.3g (rel %.3g)"
          % (d_single, max_rel_diff(single, keras)))
    if not d_ref < 1e-12:
        sys.stderr.write("nadam_reference.py: torch NAdam(foreach=True) no longer matches Keras "
                         "2.2.4's Nadam (max diff %g); the reference is unusable\n" % d_ref)
        sys.exit(3)
    fmt = lambda vals: " ".join(repr(float(v)) for v in vals)
    print("x %d %d %s" % (ROWS, COLS, fmt(c for row in X for c in row)))
    print("y %d %s" % (ROWS, fmt(Y)))
    print("init %d %s" % (len(INIT), fmt(INIT)))
    for t, p in enumerate(ref, start=1):
        print("step %d %s" % (t, fmt(p)))


if __name__ == "__main__":
    main()
