"""An independent numpy transcription of the seed's equations 1-6 (Rao & Fuentes).

Written from the paper's text (sections 3.2, 3.3 and 4.2) and docs/memories.md, not from
the Rust code: one plain, obviously-correct step at a time.
"""

from __future__ import annotations

import numpy as np


def saliency(W: np.ndarray, p: np.ndarray, lam: float) -> np.ndarray:
    """Equation 2: P_j = exp(-d_j^2/lambda) / sum_k exp(-d_k^2/lambda), d_j = ||w_j - p||."""
    d2 = np.sum((W - p) ** 2, axis=1)
    a = -d2 / lam
    a = a - a.max()  # the same distribution; avoids overflow
    e = np.exp(a)
    return e / e.sum()


def schedule(start: float, end: float, total: int, kind: str = "geometric") -> np.ndarray:
    """The temperature at each of `total` training steps (docs/memories.md, the schedule)."""
    if total == 1 or start == end:
        return np.full(total, start)
    f = np.arange(total) / (total - 1)
    if kind == "geometric":
        t = start * (end / start) ** f
    else:
        t = start + (end - start) * f
    t[-1] = end
    return t


class ReferenceMemory:
    """State: addresses W (m, n), counters c (m,), motor banks B (H, m, k)."""

    def __init__(self, W: np.ndarray, counts: np.ndarray, banks: np.ndarray, beta: float, gamma: np.ndarray):
        self.W = np.array(W, dtype=float)
        self.c = np.array(counts, dtype=float)
        self.B = np.array(banks, dtype=float)
        self.beta = beta
        self.gamma = np.asarray(gamma, dtype=float)
        self.H = self.B.shape[0]

    def train_demo(self, P: np.ndarray, M: np.ndarray, temps: np.ndarray) -> None:
        """Section 4.2 training: address space by eq. 1-3; bank i by eq. 4 with the
        saliency that the perception i steps back produced."""
        past: list[np.ndarray] = []  # past[i] = saliency of p_{t-i}
        for t in range(len(P)):
            s = saliency(self.W, P[t], temps[t])
            g = 1.0 / self.c  # g_j(t) = 1/n_j(t)
            self.W = self.W + (g * s)[:, None] * (P[t] - self.W)  # eq. 1
            self.c = self.c + s  # eq. 3
            past = [s, *past][: self.H]
            for i, s_i in enumerate(past):
                self.B[i] = self.B[i] + self.beta * s_i[:, None] * (M[t] - self.B[i])  # eq. 4

    def output(self, p: np.ndarray, lam: float) -> np.ndarray:
        """Equation 5 with bank 0."""
        return saliency(self.W, p, lam) @ self.B[0]

    def predict(self, P: np.ndarray, lam: float) -> np.ndarray:
        """Equation 6 over the estimates that exist, normalised by the sum of their gammas."""
        est = [np.stack([saliency(self.W, p, lam) @ self.B[i] for i in range(self.H)]) for p in P]
        out = np.zeros((len(P), self.B.shape[2]))
        for t in range(len(P)):
            avail = range(min(t + 1, self.H))
            num = sum(self.gamma[i] * est[t - i][i] for i in avail)
            out[t] = num / sum(self.gamma[i] for i in avail)
        return out


def learned_gamma(mem: ReferenceMemory, demos: list[tuple[np.ndarray, np.ndarray]], lam: float):
    """Non-negative least squares of the motors on the H bank estimates (steps t >= H-1),
    by projected gradient on the normal equations (an algorithm unlike the Rust one)."""
    rows, targets = [], []
    for P, M in demos:
        est = [np.stack([saliency(mem.W, p, lam) @ mem.B[i] for i in range(mem.H)]) for p in P]
        for t in range(mem.H - 1, len(P)):
            A = np.stack([est[t - i][i] for i in range(mem.H)], axis=1)  # (k, H)
            rows.append(A)
            targets.append(M[t])
    A = np.concatenate(rows)
    b = np.concatenate(targets)
    G = A.T @ A
    c = A.T @ b
    x = np.full(mem.H, 1.0 / mem.H)
    step = 1.0 / np.linalg.eigvalsh(G).max()
    for _ in range(200_000):
        x_new = np.maximum(0.0, x - step * (G @ x - c))
        if np.max(np.abs(x_new - x)) < 1e-15:
            x = x_new
            break
        x = x_new
    return x / x.sum()
