#!/usr/bin/python3
"""Peer figures for `equilibria bench` (issue 11): what a researcher would write in Python.

The same problem as tests/bench/bench_policy.cpp, on the same kind of network: a 6-300-300-2
ReLU MLP fitted with Adam (lr 1e-3, batch 32) to the arm-like map below, evaluated in float64.
  * SQP: scipy.optimize.minimize(method="SLSQP") of ||u||^2 + lam ||u - u0||^2 subject to
    phi(u) = x_ref and 0 <= u <= 1, analytic Jacobian in numpy, start at u0, targets
    x_ref = phi(clip(u0 + U(-spread, spread)^6, 0, 1)); success: SLSQP success and
    |phi(u*) - x_ref| < 1e-4 m.
  * phi alone and phi + Jacobian at u0 (numpy), microseconds per call.
  * one train call: 20 epochs, batch 32, Adam, N = 1200, float32, PyTorch, one thread.
Prints one JSON object (and writes it with --json FILE). Use /usr/bin/python3 (Debian's torch).
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402
import torch  # noqa: E402

U0 = np.array([0.23, 0.1, 0.1, 0.1, 0.2, 0.1])


def arm_map(u):
    """Smooth R^6 -> R^2 stand-in for the muscle-to-hand map (metres), as in bench_policy."""
    ds, de, db = u[..., 0] - u[..., 1], u[..., 2] - u[..., 3], u[..., 4] - u[..., 5]
    cc = u.sum(axis=-1) / 6.0
    q1 = 0.35 + 1.1 * np.tanh(1.5 * ds + 0.6 * db) + 0.2 * cc
    q2 = 1.30 + 1.0 * np.tanh(1.5 * de + 0.6 * db) - 0.3 * cc * cc
    return np.stack([0.31 * np.cos(q1) + 0.34 * np.cos(q1 + q2),
                     0.31 * np.sin(q1) + 0.34 * np.sin(q1 + q2)], axis=-1)


def make_net():
    return torch.nn.Sequential(torch.nn.Linear(6, 300), torch.nn.ReLU(),
                               torch.nn.Linear(300, 300), torch.nn.ReLU(),
                               torch.nn.Linear(300, 2))


def train(net, u, x, epochs, gen):
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    for _ in range(epochs):
        order = torch.randperm(u.shape[0], generator=gen)
        for i in range(0, u.shape[0], 32):
            idx = order[i:i + 32]
            opt.zero_grad()
            loss = ((net(u[idx]) - x[idx]) ** 2).mean()
            loss.backward()
            opt.step()


def percentile(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(p / 100.0 * len(v)) - 1))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--targets", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--fit-epochs", type=int, default=60)
    ap.add_argument("--spread", type=float, default=0.1)
    ap.add_argument("--lam", type=float, default=1.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(a.seed)
    gen = torch.Generator().manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    u_data = rng.uniform(0.0, 1.0, size=(1200, 6))
    ut, xt = (torch.from_numpy(u_data.astype(np.float32)),
              torch.from_numpy(arm_map(u_data).astype(np.float32)))

    # one train call of the paper's schedule, timed (a fresh net each repeat)
    train_s = []
    for _ in range(a.repeats):
        net = make_net()
        t0 = time.perf_counter()
        train(net, ut, xt, 20, gen)
        train_s.append(time.perf_counter() - t0)

    # the SQP network: fitted longer, not timed
    net = make_net()
    train(net, ut, xt, a.fit_epochs, gen)
    W = [m.weight.detach().double().numpy() for m in net if isinstance(m, torch.nn.Linear)]
    b = [m.bias.detach().double().numpy() for m in net if isinstance(m, torch.nn.Linear)]

    def phi(u):
        h1 = np.maximum(W[0] @ u + b[0], 0.0)
        h2 = np.maximum(W[1] @ h1 + b[1], 0.0)
        return W[2] @ h2 + b[2]

    def jac(u):
        p1 = W[0] @ u + b[0]
        p2 = W[1] @ np.maximum(p1, 0.0) + b[1]
        back = (W[2] * (p2 > 0.0)) @ W[1]
        return (back * (p1 > 0.0)) @ W[0]

    def phi_and_jac(u):
        return phi(u), jac(u)

    def micro(f, n=2000):
        for _ in range(50):
            f(U0)
        t0 = time.perf_counter()
        for _ in range(n):
            f(U0)
        return 1e6 * (time.perf_counter() - t0) / n

    us_phi, us_phi_jac = micro(phi), micro(phi_and_jac)
    u_targets = np.clip(U0 + rng.uniform(-a.spread, a.spread, size=(a.targets, 6)), 0.0, 1.0)
    x_refs = [phi(u) for u in u_targets]

    def solve(x_ref):
        cons = {"type": "eq", "fun": lambda u: phi(u) - x_ref, "jac": jac}
        return minimize(lambda u: float(u @ u + a.lam * (u - U0) @ (u - U0)), U0.copy(),
                        jac=lambda u: 2.0 * u + 2.0 * a.lam * (u - U0), method="SLSQP",
                        bounds=[(0.0, 1.0)] * 6, constraints=[cons],
                        options={"ftol": 1e-9, "maxiter": 100})

    solve(x_refs[0])
    times, pass_medians, nfev, njev, ok = [], [], [], [], 0
    for rep in range(a.repeats):
        this_pass = []
        for x_ref in x_refs:
            t0 = time.perf_counter()
            r = solve(x_ref)
            this_pass.append(time.perf_counter() - t0)
            if rep == 0:
                nfev.append(r.nfev)
                njev.append(r.njev)
                ok += int(bool(r.success) and np.linalg.norm(phi(r.x) - x_ref) < 1e-4)
        pass_medians.append(statistics.median(this_pass))
        times += this_pass
    out = {"peer": "python3 numpy/scipy/torch", "scipy_slsqp_median_ms":
           1e3 * statistics.median(pass_medians), "scipy_slsqp_p99_ms": 1e3 * percentile(times, 99),
           "scipy_function_evaluations_mean": statistics.mean(nfev),
           "scipy_jacobian_evaluations_mean": statistics.mean(njev),
           "scipy_success_rate": ok / a.targets, "numpy_phi_us": us_phi,
           "numpy_phi_jacobian_us": us_phi_jac,
           "torch_train_call_s_median": statistics.median(train_s),
           "targets": a.targets, "repeats": a.repeats, "loadavg": list(os.getloadavg())}
    text = json.dumps(out)
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    sys.exit(main())
