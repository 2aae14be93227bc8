"""Crack studies that scale out: frequencies over a grid of crack positions and depths, on Dask.

Work is cut into chunks; each task evaluates its scenarios' cracked elements in one batched
kernel call, then replaces that element's contribution in the (once assembled) uncracked
system and solves each eigenproblem. Tasks run on a local cluster by default or on any
`distributed` scheduler. Finished chunks are gathered as they complete, so a worker lost
mid-run costs only its unfinished chunks, which the scheduler reschedules.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from symrotor.model import Crack, Rotor
from symrotor.threads import limited_blas


@dataclass(frozen=True)
class SweepResult:
    x: np.ndarray  # (n,) m
    depth: np.ndarray  # (n,)
    frequencies: np.ndarray  # (n, n_modes) rad/s
    baseline: np.ndarray  # (n_modes,) uncracked, rad/s
    speed: float
    seconds: float  # wall time, cluster start included
    workers: int
    compute_seconds: float = float("nan")  # wall time of the tasks, after every worker is warm

    @property
    def throughput(self) -> float:
        """Scenarios per second of the warm workers."""
        return len(self.x) / self.compute_seconds

    def table(self) -> dict[str, np.ndarray]:
        cols = {"x": self.x, "depth": self.depth, "speed": np.full(len(self.x), self.speed)}
        for j in range(self.frequencies.shape[1]):
            cols[f"f{j + 1}"] = self.frequencies[:, j]
        return cols


@limited_blas
def evaluate_chunk(rotor_dict: dict, xs: np.ndarray, depths: np.ndarray, speed: float, n_modes: int,
                   fault_file: str | None = None) -> np.ndarray:  # fmt: skip
    """Frequencies (len(xs), n_modes) of the rotor with one crack at each (x, depth).

    `fault_file` is a fault-injection hook for testing resilience: when given and absent, the
    worker creates it and exits abruptly (as a crashed machine would).
    """
    if fault_file is not None and not os.path.exists(fault_file):
        open(fault_file, "w").close()
        os._exit(17)
    from symrotor.analysis.modal import eigen_pencil, modes_from_eigen
    from symrotor.analysis.state import pencil
    from symrotor.analysis.static import free_motion_counts
    from symrotor.assemble import assemble_system, element_free_positions
    from symrotor.kernels import element_batch
    from symrotor.model.discretize import discretize

    rotor = Rotor.from_dict(rotor_dict)
    base = assemble_system(rotor)
    n_rigid = 2 * sum(free_motion_counts(base).values())
    M0, G0, K0, C0 = (base.reduced(k).toarray() for k in ("M", "G", "K", "C"))
    # every scenario's cracked element in one batched kernel call
    discs = [discretize(rotor.with_cracks((Crack(float(x), float(d)),))) for x, d in zip(xs, depths, strict=True)]
    elems = np.array([dz.crack_element[0] for dz in discs])
    rows = np.vstack([dz.params[e] for dz, e in zip(discs, elems, strict=True)])
    new = element_batch(rows)
    old = element_batch(base.disc.params[elems])
    out = np.full((len(xs), n_modes), np.nan)
    for k, e in enumerate(elems):
        a_i, f_i = element_free_positions(base, int(e))
        M, G, K = M0.copy(), G0.copy(), K0.copy()
        for X, parts in ((M, ("Mt", "Mr", "Mphi")), (G, ("G",)), (K, ("Ke", "Ks", "Kphi"))):
            d = sum(new[p][k] - old[p][k] for p in parts)
            X[np.ix_(f_i, f_i)] += d[np.ix_(a_i, a_i)]
        A, B = pencil(M, speed * G + C0, K)
        eig = eigen_pencil(A, B, left=False, n_rigid=n_rigid)
        f = [m.frequency for m in modes_from_eigen(base, eig, n_modes)]
        out[k, : len(f)] = f
    return out


def chunks(n: int, workers: int, min_size: int = 4) -> list[slice]:
    size = max(min_size, int(np.ceil(n / (4 * max(workers, 1)))))
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def sweep(rotor: Rotor, xs: np.ndarray, depths: np.ndarray, speed: float, n_modes: int = 6,
          scheduler: str | None = None, workers: int = 2, progress: bool = True,
          fault_file: str | None = None) -> SweepResult:  # fmt: skip
    """Frequencies over the grid xs x depths (every pair) on Dask."""
    import time

    from distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    from symrotor.analysis.modal import modal

    X, D = np.meshgrid(np.asarray(xs, float), np.asarray(depths, float), indexing="ij")
    X, D = X.ravel(), D.ravel()
    base = rotor.with_cracks(())
    rd = base.to_dict()
    t0 = time.perf_counter()
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        n_workers = len(client.scheduler_info()["workers"]) or workers
        # warm every worker (imports, kernel load) so that compute_seconds is the steady rate
        client.run(evaluate_chunk, rd, X[:1], D[:1], speed, n_modes)
        t1 = time.perf_counter()
        parts = chunks(len(X), n_workers)
        futures = {}
        for j, s in enumerate(parts):
            fut = client.submit(evaluate_chunk, rd, X[s], D[s], speed, n_modes, fault_file if j == 0 else None,
                                pure=False, retries=2, key=f"symrotor-sweep-{j}-{os.getpid()}-{time.time_ns()}")  # fmt: skip
            futures[fut] = s
        out = np.full((len(X), n_modes), np.nan)
        bar = tqdm(total=len(X), desc="sweep", unit="scenario", disable=not progress)
        for fut in as_completed(list(futures)):
            s = futures[fut]
            out[s] = fut.result()  # kept on the client as soon as it is done
            bar.update(s.stop - s.start)
        bar.close()
        t2 = time.perf_counter()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    f0 = modal(base, speed, n_modes).frequencies[:n_modes]
    return SweepResult(X, D, out, f0, float(speed), time.perf_counter() - t0, n_workers, t2 - t1)


def write_parquet(result: SweepResult, path: str) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from symrotor.output import atomic_path

    table = pa.table(result.table())
    with atomic_path(path, "--out") as tmp:
        pq.write_table(table, tmp)


def contour_figure(result: SweepResult, mode: int = 0):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs, ds = np.unique(result.x), np.unique(result.depth)
    Z = (result.frequencies[:, mode] / result.baseline[mode] - 1).reshape(len(xs), len(ds)) * 100
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cs = ax.contourf(xs, ds, Z.T, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label=f"change of mode {mode + 1} frequency [%]")
    ax.set_xlabel("crack position x [m]")
    ax.set_ylabel("crack depth a/D")
    ax.set_title(f"Crack sweep at {result.speed:g} rad/s")
    return fig
