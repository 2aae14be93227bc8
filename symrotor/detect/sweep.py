"""Crack studies that scale out: frequencies over a grid of crack positions and depths, on Dask.

Work is cut into chunks; each task evaluates its scenarios' cracked elements in one batched
kernel call, then replaces that element's contribution in the (once assembled) uncracked
system and solves each eigenproblem. Tasks run on a local cluster by default or on any
`distributed` scheduler. Finished chunks are gathered as they complete, so a worker lost
mid-run costs only its unfinished chunks, which the scheduler reschedules.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import warnings
from dataclasses import dataclass

import numpy as np

from symrotor.analysis.notices import quietly
from symrotor.assembly import assemble_system
from symrotor.laws.compliance import DEFAULT_LAW, law_of
from symrotor.model import Crack, InputError, Rotor
from symrotor.results import Plottable
from symrotor.threads import limited_blas


@dataclass(frozen=True, repr=False)
class SweepResult(Plottable):
    x: np.ndarray  # (n,) m
    depth: np.ndarray  # (n,)
    frequencies: np.ndarray  # (n, n_modes) rad/s
    baseline: np.ndarray  # (n_modes,) uncracked, rad/s
    speed: float
    seconds: float  # wall time, cluster start included
    workers: int
    compute_seconds: float = float("nan")  # wall time of the tasks, after every worker is warm
    feature: np.ndarray | None = None  # (n,) response at the loaded DOF [m or rad], with a load
    feature_name: str | None = None  # its column: static_n{node}_{dof} or amp_n{node}_{dof}
    feature_baseline: float | None = None  # the feature of the uncracked rotor

    @property
    def throughput(self) -> float:
        """Scenarios per second of the warm workers."""
        return len(self.x) / self.compute_seconds

    def table(self) -> dict[str, np.ndarray]:
        cols = {"x": self.x, "depth": self.depth, "speed": np.full(len(self.x), self.speed)}
        for j in range(self.frequencies.shape[1]):
            cols[f"f{j + 1}"] = self.frequencies[:, j]
        if self.feature is not None:
            cols[self.feature_name] = self.feature
        return cols

    def as_dict(self) -> dict:
        return {
            "speed": self.speed,
            "workers": self.workers,
            "seconds": self.seconds,
            "baseline": self.baseline.tolist(),
            "columns": {k: np.asarray(v).tolist() for k, v in self.table().items()},
        }

    def rows(self) -> list[dict]:
        cols = self.table()
        return [{k: float(v[i]) for k, v in cols.items()} for i in range(len(self.x))]

    def figure(self, mode: int = 0):
        """The change of mode `mode`'s frequency over position and depth (`contour_figure`)."""
        return contour_figure(self, mode)

    def _summary(self) -> str:
        return f"{len(self.x)} scenarios, {self.frequencies.shape[1]} modes, {self.workers} workers"


def feature_name(load) -> str:
    """Column of the response feature of a step (static deflection) or harmonic (amplitude) load."""
    from symrotor.io import channel_name

    return f"{'static' if load.kind == 'step' else 'amp'}_{channel_name(load.node, load.dof)}"


def response_feature(load, system, M: np.ndarray, G: np.ndarray, K: np.ndarray, C: np.ndarray, speed: float) -> float:
    """The response at the loaded DOF from free-DOF matrices: static deflection for a step
    (with `static_dofs`' reference for a rotor free in torsion), steady-state amplitude |u| of
    (K - w^2 M + i w (W G + C)) u = F for a harmonic load."""
    from symrotor.analysis.static import static_dofs
    from symrotor.assembly import dof_index

    at = int(np.flatnonzero(system.free == dof_index(load.node, load.dof))[0])
    F = np.zeros(len(system.free))
    F[at] = load.amplitude
    if load.kind == "step":
        keep = static_dofs(system, system.expand(F))
        return float(np.linalg.solve(K[np.ix_(keep, keep)], F[keep])[np.flatnonzero(keep) == at][0])
    om = load.frequency
    return float(abs(np.linalg.solve(K - om * om * M + 1j * om * (speed * G + C), F)[at]))


@limited_blas
def evaluate_chunk(
    rotor_dict: dict,
    xs: np.ndarray,
    depths: np.ndarray,
    speed: float,
    n_modes: int,
    load=None,
    law: str = DEFAULT_LAW,
) -> np.ndarray:
    """Frequencies (len(xs), n_modes) of the rotor with one crack (compliance `law`) at each
    (x, depth); with a
    `load` (step or harmonic Load) one more column: the static deflection, or the steady-state
    amplitude |u| of (K - w^2 M + i w (W G + C)) u = F, at the loaded DOF.

    """
    from symrotor.analysis.modal import eigen_pencil, modes_from_eigen, rigid_count
    from symrotor.analysis.state import pencil
    from symrotor.analysis.unstable import unstable_entries
    from symrotor.assembly import assemble_system, element_free_positions
    from symrotor.kernels import element_batch
    from symrotor.model.discretize import discretize

    rotor = Rotor.from_dict(rotor_dict)
    base = assemble_system(rotor)
    n_rigid = rigid_count(base)
    M0, G0, K0, C0 = (base.reduced(k).toarray() for k in ("M", "G", "K", "C"))
    # every scenario's cracked element in one batched kernel call
    discs = [
        discretize(rotor.with_cracks((Crack(float(x), float(d), compliance=law),)))
        for x, d in zip(xs, depths, strict=True)
    ]
    elems = np.array([dz.crack_element[0] for dz in discs])
    rows = np.vstack([dz.params[e] for dz, e in zip(discs, elems, strict=True)])
    new = element_batch(rows)
    old = element_batch(base.disc.params[elems])
    out = np.full((len(xs), n_modes + (load is not None)), np.nan)
    unstable = False
    for k, e in enumerate(elems):
        a_i, f_i = element_free_positions(base, int(e))
        M, G, K = M0.copy(), G0.copy(), K0.copy()
        for X, parts in ((M, ("Mt", "Mr", "Mphi")), (G, ("G",)), (K, ("Ke", "Ks", "Kphi"))):
            d = sum(new[p][k] - old[p][k] for p in parts)
            X[np.ix_(f_i, f_i)] += d[np.ix_(a_i, a_i)]
        A, B = pencil(M, speed * G + C0, K)
        eig = eigen_pencil(A, B, left=False, n_rigid=n_rigid)
        modes = modes_from_eigen(base, eig, n_modes)
        f = [m.frequency for m in modes]
        out[k, : len(f)] = f
        unstable = unstable or bool(unstable_entries(speed, [m.damping_ratio for m in modes]))
        if load is not None:
            out[k, n_modes] = response_feature(load, base, M, G, K, C0, speed)
    if unstable:  # one message for the whole sweep (the client says each distinct one once)
        warnings.warn(
            f"{rotor.source}: sweep: the rotor is unstable at {speed:g} rad/s in some scenarios (a mode with "
            "negative damping among those reported): their frequencies are those of growing modes",
            UserWarning,
            stacklevel=2,
        )
    return out


def on_worker(fn, *args):
    """(fn(*args), the warnings it raised: (category, message), each once) on a Dask worker,
    instead of printed in the worker's own format, every worker and chunk again: the client
    says each once (`say_once`)."""
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        out = fn(*args)
    return out, list(dict.fromkeys((w.category, str(w.message)) for w in said))


def worker_chunk(*args) -> tuple[np.ndarray, list[tuple[type, str]]]:
    """`evaluate_chunk` on a Dask worker (`on_worker`)."""
    return on_worker(evaluate_chunk, *args)


def say_once(said: list[tuple[type, str]]) -> None:
    """The workers' warnings, each distinct one once, in this process."""
    for category, message in dict.fromkeys(said):
        warnings.warn(message, category, stacklevel=3)


def chunks(n: int, workers: int, min_size: int = 4) -> list[slice]:
    size = max(min_size, int(np.ceil(n / (4 * max(workers, 1)))))
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def uncracked_feature(rotor_dict: dict, speed: float, load) -> float:
    """The response feature of the uncracked rotor (as `evaluate_chunk` computes it)."""
    from symrotor.assembly import assemble_system

    base = assemble_system(Rotor.from_dict(rotor_dict))
    return response_feature(load, base, *(base.reduced(k).toarray() for k in ("M", "G", "K", "C")), speed)


LOCAL_SECONDS = 8.0  # measured: a 2-worker LocalCluster starts in 5-20 s on these machines


def _in_process(
    base: Rotor,
    rd: dict,
    X: np.ndarray,
    D: np.ndarray,
    speed: float,
    n_modes: int,
    load,
    first,
    t0: float,
    progress: bool,
    law: str = DEFAULT_LAW,
) -> SweepResult:
    """The sweep in this process, chunk by chunk (the first scenario already evaluated)."""
    import time

    from tqdm import tqdm

    out = np.full((len(X), n_modes + (load is not None)), np.nan)
    out[:1] = first
    t1 = time.perf_counter()
    with tqdm(total=len(X), initial=1, desc="sweep", unit="scenario", disable=not progress) as bar:
        for s in chunks(len(X) - 1, 16):
            s = slice(s.start + 1, s.stop + 1)
            out[s] = evaluate_chunk(rd, X[s], D[s], speed, n_modes, load, law)
            bar.update(s.stop - s.start)
    t2 = time.perf_counter()
    return _result(base, rd, X, D, speed, n_modes, load, out, t0, 1, t2 - t1)


def _result(
    base: Rotor,
    rd: dict,
    X,
    D,
    speed: float,
    n_modes: int,
    load,
    out: np.ndarray,
    t0: float,
    workers: int,
    compute: float,
) -> SweepResult:
    import time

    from symrotor.analysis.modal import modal

    with quietly():  # the sweep says once what its scenarios met
        f0 = modal(base, speed, n_modes).frequencies[:n_modes]
    feat: tuple = (None, None, None)
    if load is not None:
        feat = (out[:, n_modes], feature_name(load), float(uncracked_feature(rd, speed, load)))
    return SweepResult(X, D, out[:, :n_modes], f0, float(speed), time.perf_counter() - t0, workers, compute, *feat)


ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(\d{1,5})$")
CONNECT_SECONDS = 10  # a scheduler that does not answer within this is reported as unreachable


def scheduler_address(text: str) -> str:
    """`text` if it reads as a Dask scheduler address ([PROTOCOL://]HOST:PORT), else InputError."""
    m = ADDRESS.match(text.strip())
    if not m or not 0 < int(m.group(1)) < 65536:
        raise InputError("scheduler", text, "not a Dask scheduler address (expected tcp://HOST:PORT)")
    return text.strip()


def connect(address: str):
    """A distributed Client on the scheduler at `address`; InputError when nothing there speaks
    Dask: a refused or silent port, or a peer whose bytes are not Dask frames (distributed then
    reads them as a length and fails to allocate it)."""
    import gc
    import logging

    from distributed import Client

    address = scheduler_address(address)
    log = logging.getLogger("distributed")
    level, log.level = log.level, logging.CRITICAL
    hook, sys.unraisablehook = sys.unraisablehook, lambda _: None  # the half-made Client's __del__
    try:
        return Client(address, timeout=f"{CONNECT_SECONDS}s")
    except Exception as exc:  # noqa: BLE001  (any failure to hand-shake: not a Dask scheduler)
        why = "no answer" if isinstance(exc, (OSError, TimeoutError)) else "the peer does not speak Dask"
        del exc
    finally:
        gc.collect()
        sys.unraisablehook = hook
        log.level = level
    raise InputError("scheduler", address, f"no Dask scheduler at this address ({why})")


@contextlib.contextmanager
def terminate_as_interrupt():
    """SIGTERM raises KeyboardInterrupt inside the block (in the main thread), so a terminated
    sweep shuts its cluster down as an interrupted one does."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def shut_down_quietly(client, cluster) -> None:
    """Close the client and the local cluster after an interrupt without the workers' and
    nanny's log lines (they would print tracebacks of the cancelled tasks). Further interrupts
    are ignored while it closes: a second Ctrl-C would leave the nannies half-started."""
    import logging
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    for part in (client, cluster):
        if part is not None:
            with contextlib.suppress(Exception):
                part.close(timeout=5)


def restore_interrupts() -> None:
    """Ctrl-C raises KeyboardInterrupt again (after `shut_down_quietly` ignored it)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)


def sweep(
    rotor: Rotor,
    xs: np.ndarray,
    depths: np.ndarray,
    speed: float,
    n_modes: int = 6,
    scheduler: str | None = None,
    workers: int = 2,
    progress: bool = True,
    load=None,
    in_process: bool | None = None,
    law: str | None = None,
) -> SweepResult:
    """Frequencies over the grid xs x depths (every pair) on Dask; with a step or harmonic
    `load`, also the response at its DOF (`evaluate_chunk`). Without a scheduler, a grid that
    would be done before a local cluster starts (or `workers` = 1) runs in this process
    (`in_process`: True / False forces the choice). The cracks follow the compliance `law`
    (default: the rotor's cracks' law, else the default law), and their depths its range."""
    import time

    X, D = np.meshgrid(np.asarray(xs, float), np.asarray(depths, float), indexing="ij")
    X, D = X.ravel(), D.ravel()
    crack_law = law_of(rotor, law)
    if np.any(D <= 0) or np.any(D > crack_law.max_depth):
        raise InputError(
            "depths",
            f"{D.min():g}..{D.max():g}",
            f"must lie in (0, {crack_law.max_depth:g}] (the {crack_law.name} law's range)",
        )
    law = crack_law.name
    base = rotor.with_cracks(())
    pairs = len(assemble_system(base).free)  # a rotor of n free DOFs has at most n mode pairs
    if n_modes > pairs:
        raise InputError("n_modes", str(n_modes), f"the rotor has {pairs} free DOFs, so at most {pairs} modes")
    rd = base.to_dict()
    t0 = time.perf_counter()
    if not scheduler and in_process is not False:
        # size the job first: one scenario here; a grid that would finish before a local cluster
        # has started (LOCAL_SECONDS) runs in this process, without Dask
        first = evaluate_chunk(rd, X[:1], D[:1], speed, n_modes, load, law)
        per = time.perf_counter() - t0
        if in_process or workers <= 1 or per * (len(X) - 1) < LOCAL_SECONDS:
            return _in_process(base, rd, X, D, speed, n_modes, load, first, t0, progress, law)
    with terminate_as_interrupt():
        return _on_dask(base, rd, X, D, speed, n_modes, load, law, scheduler, workers, progress, t0)


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int, tasks: int):
    """A Dask client: of the given scheduler's cluster, or of a local one started here (no
    fixed ports, no more workers than `tasks`, the workers' own log lines hidden: cancelled
    tasks after an interrupt), shut down quietly on Ctrl-C and closed after."""
    import logging

    from distributed import Client, LocalCluster

    cluster = client = None
    try:
        if scheduler:
            client = connect(scheduler)
        else:
            cluster = LocalCluster(
                n_workers=max(1, min(workers, tasks)),
                threads_per_worker=1,
                processes=True,
                scheduler_port=0,
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)
    except KeyboardInterrupt:
        shut_down_quietly(client, cluster)
        restore_interrupts()
        raise
    try:
        yield client
    except KeyboardInterrupt:
        shut_down_quietly(client, cluster)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        restore_interrupts()


def task_key(kind: str, j: int) -> str:
    """A task key unique to this process and call (its chunk `j`; fault-injecting tests look
    for the sweep's first, `symrotor-sweep-0-`)."""
    import time

    return f"symrotor-{kind}-{j}-{os.getpid()}-{time.time_ns()}"


def _on_dask(base, rd, X, D, speed, n_modes, load, law, scheduler, workers, progress, t0) -> SweepResult:
    """The sweep on a Dask cluster: the given scheduler's, or a local one started here (`load`:
    the response feature's load, `law`: the cracks' compliance law)."""
    import time

    from distributed import as_completed
    from tqdm import tqdm

    with dask_client(scheduler, workers, len(X)) as client:
        n_workers = len(client.scheduler_info()["workers"]) or workers
        # warm every worker (imports, kernel load) so that compute_seconds is the steady rate
        said = [
            w for _, ws in client.run(worker_chunk, rd, X[:1], D[:1], speed, n_modes, load, law).values() for w in ws
        ]
        t1 = time.perf_counter()
        parts = chunks(len(X), n_workers)
        futures = {}
        for j, s in enumerate(parts):
            fut = client.submit(
                worker_chunk, rd, X[s], D[s], speed, n_modes, load, law, pure=False, retries=2, key=task_key("sweep", j)
            )
            futures[fut] = s
        out = np.full((len(X), n_modes + (load is not None)), np.nan)
        with tqdm(total=len(X), desc="sweep", unit="scenario", disable=not progress) as bar:
            for fut in as_completed(list(futures)):
                s = futures[fut]
                out[s], chunk_said = fut.result()  # kept on the client as soon as it is done
                said += chunk_said
                bar.update(s.stop - s.start)
        t2 = time.perf_counter()
    say_once(said)
    return _result(base, rd, X, D, speed, n_modes, load, out, t0, n_workers, t2 - t1)


def contour_figure(result: SweepResult, mode: int = 0):
    """Change of mode `mode`'s frequency [%] over position and depth; with a response feature,
    its change [%] beside it."""
    from symrotor.plots import subplots

    xs, ds = np.unique(result.x), np.unique(result.depth)
    panels = [
        ((result.frequencies[:, mode] / result.baseline[mode] - 1) * 100, f"change of mode {mode + 1} frequency [%]")
    ]
    if result.feature is not None:
        panels.append((100 * (result.feature / result.feature_baseline - 1), f"change of {result.feature_name} [%]"))
    fig, axes = subplots(1, len(panels), figsize=(7 * len(panels), 4.5), squeeze=False)
    for ax, (z, label) in zip(axes[0], panels, strict=True):
        Z = z.reshape(len(xs), len(ds))
        if len(xs) > 1 and len(ds) > 1:
            cs = ax.contourf(xs, ds, Z.T, levels=20, cmap="viridis")
            fig.colorbar(cs, ax=ax, label=label)
            ax.set_xlabel("crack position x [m]")
            ax.set_ylabel("crack depth a/D")
        else:  # a one-dimensional grid: lines (one per depth, or one per position)
            by_x = len(xs) > 1 or len(ds) == 1
            for j in range(len(ds) if by_x else len(xs)):
                ax.plot(
                    xs if by_x else ds,
                    Z[:, j] if by_x else Z[j, :],
                    "o-",
                    label=f"a/D = {ds[j]:g}" if by_x else f"x = {xs[j]:g} m",
                )
            ax.set_xlabel("crack position x [m]" if by_x else "crack depth a/D")
            ax.set_ylabel(label)
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
        ax.set_title(f"Crack sweep at {result.speed:g} rad/s")
    fig.tight_layout()
    return fig
