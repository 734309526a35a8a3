"""The box a submission's kernel runs in: bubblewrap namespaces, an unprivileged uid, limits.

:func:`kernel_command` builds the command line that starts one student kernel:

* ``setpriv`` (only when the grader runs as root) drops to an unprivileged
  uid of its own (:func:`new_sandbox_uid`), so nothing outside the sandbox that
  root owns is writable or readable by owner bits, and two sandboxes of
  parallel workers do not share a process count;
* ``prlimit`` sets the limits: address space (memory), processes and threads,
  file size, CPU seconds, open files, no core dumps;
* ``bwrap`` (Debian's ``bubblewrap``) starts the kernel in new user, pid,
  mount, IPC, UTS, cgroup and network namespaces as uid 1000 with no
  capabilities, no further user namespaces and a new session (no terminal to
  inject keystrokes into), and ends every process in it when the grader's
  worker goes away (``--die-with-parent`` + the pid namespace).

What the kernel sees: the system (``/usr`` and a few ``/etc`` files) and the
virtual environment and Python installation read-only, the course library
read-only as its *grading build* (:mod:`pptutor.grading.build`: no
``pptutor/grading``, reference implementations of graded functions guarded),
``assets/`` read-only, its own copy of the notebook in a fresh home directory
(a size-limited tmpfs, like ``/tmp`` and ``/dev/shm``), a minimal environment,
and one bind-mounted directory holding the connection file and the ZMQ
``ipc://`` sockets it talks to the grader over. Not visible: ``solutions/``,
``tests/``, the graders, other submissions, the instructor's home, the
grader's processes and environment, the network.
"""
from __future__ import annotations

import dataclasses
import functools
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from pptutor.paths import ROOT

#: Where the notebook's copy and the kernel's working directory are inside the sandbox.
HOME = "/home/student"
#: uid and gid of the kernel inside its user namespace.
INNER_UID = 1000
#: Outer uids used for sandboxes when the grader runs as root: [BASE, BASE + SPAN), no user's.
OUTER_UID_BASE = 200_000
OUTER_UID_SPAN = 100_000

_ETC = ("ld.so.cache", "ld.so.conf", "ld.so.conf.d", "localtime", "nsswitch.conf", "hosts",
        "ssl/certs", "ca-certificates", "fonts", "alternatives", "mime.types")


@dataclasses.dataclass(frozen=True)
class Limits:
    """Resource limits of one sandboxed kernel (each process in it, for memory and CPU)."""

    memory_mb: int = 4096          # address space per process
    processes: int = 256           # processes and threads of the sandbox's uid
    file_size_mb: int = 64         # largest file it may write
    cpu_seconds: int = 900         # CPU time per process
    tmpfs_mb: int = 256            # each of home, /tmp and /dev/shm
    open_files: int = 512

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{f.name} must be a positive int, got {v!r}")


_LAST = [0]


def new_sandbox_uid() -> int:
    """A fresh outer uid for the next sandbox (root only): random in the span, never the last one, and one
    that no live process holds, so neither a fork bomb still being torn down nor a sandbox of another
    grader on this machine counts against the next notebook's process limit."""
    for _ in range(64):
        uid = OUTER_UID_BASE + secrets.randbelow(OUTER_UID_SPAN)
        if uid != _LAST[0] and _own_process_count(uid) == 0:
            break
    _LAST[0] = uid
    return uid


def _running_as_root() -> bool:
    return os.geteuid() == 0


def _own_process_count(uid: int) -> int:
    count = 0
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                if entry.stat().st_uid == uid:
                    count += len(os.listdir(f"/proc/{entry.name}/task"))
            except OSError:
                continue
    return count


def _system_mounts() -> list[tuple[str, str, str]]:
    """(kind, source, destination) of the read-only system: /usr, /etc pieces, Python, the venv."""
    mounts: list[tuple[str, str, str]] = []
    for top in ("/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32"):
        if os.path.islink(top):
            mounts.append(("symlink", os.readlink(top), top))
        elif os.path.isdir(top):
            mounts.append(("ro", top, top))
    for name in _ETC:
        mounts.append(("ro-try", f"/etc/{name}", f"/etc/{name}"))
    prefixes = {os.path.realpath(sys.base_prefix), os.path.realpath(sys.prefix), os.path.abspath(sys.prefix),
                os.path.dirname(os.path.dirname(os.path.realpath(sys.executable)))}
    for p in sorted(prefixes):
        if p != "/usr" and not p.startswith("/usr/") and os.path.isdir(p):
            mounts.append(("ro", p, p))
    return mounts


def _mount_args(mounts: list[tuple[str, str, str]]) -> list[str]:
    """bwrap arguments for ``mounts``, creating every parent directory world-traversable first."""
    args: list[str] = []
    made = {"/", "/usr", "/etc", "/dev", "/proc", "/tmp"}
    flag = {"ro": "--ro-bind", "ro-try": "--ro-bind-try", "rw": "--bind"}
    for kind, src, dest in mounts:
        parents = list(Path(dest).parents)[::-1]
        for parent in parents:
            if str(parent) not in made:
                args += ["--perms", "0755", "--dir", str(parent)]
                made.add(str(parent))
        if kind == "symlink":
            args += ["--symlink", src, dest]
        else:
            args += [flag[kind], src, dest]
    return args


def plain_environment(home: str, grader_id: str = "") -> dict[str, str]:
    """The kernel's whole environment: no variable of the grader's own passes through."""
    return {"HOME": home, "USER": "student", "LOGNAME": "student", "LANG": "C.UTF-8",
            "PATH": f"{os.path.dirname(os.path.abspath(sys.executable))}:/usr/local/bin:/usr/bin:/bin",
            "TMPDIR": "/tmp" if home == HOME else home, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1", "PYDEVD_DISABLE_FILE_VALIDATION": "1",
            "MPLCONFIGDIR": f"{home}/.config/matplotlib", "PPTUTOR_GRADER": grader_id,
            "PPTUTOR_ROOT": str(ROOT)}


def _environment(grader_id: str) -> list[str]:
    env = plain_environment(HOME, grader_id)
    args = ["--clearenv"]
    for k, v in env.items():
        args += ["--setenv", k, v]
    return args


def _namespaces(as_root: bool) -> list[str]:
    """Namespaces of the outer bubblewrap: all of them, the user namespace only when not root."""
    common = ["--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
              "--hostname", "sandbox", "--die-with-parent", "--new-session"]
    if as_root:
        return common
    return common + ["--unshare-user", "--disable-userns", "--uid", str(INNER_UID), "--gid", str(INNER_UID)]


def _inner_user(uid: int) -> list[str]:
    """Root only: drop to the sandbox uid, then a second bubblewrap makes the user namespace."""
    uid = str(uid)
    return ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--"]


def _user_namespace() -> list[str]:
    # --dev-bind: a bind made inside a user namespace is nodev; the few device nodes of /dev stay usable
    return ["bwrap", "--unshare-user", "--disable-userns", "--uid", str(INNER_UID), "--gid", str(INNER_UID),
            "--die-with-parent", "--bind", "/", "/", "--dev-bind", "/dev", "/dev", "--"]


def sandbox_mounts(box: Path, ipc_dir: Path, build_pkg: Path | None, notebook_name: str,
                   limits: Limits) -> list[str]:
    """bubblewrap's filesystem arguments for a sandbox whose host files are in ``box``."""
    tmpfs = str(limits.tmpfs_mb * 1024 * 1024)
    mounts = _system_mounts()
    mounts += [("ro", str(box / "passwd"), "/etc/passwd"), ("ro", str(box / "group"), "/etc/group")]
    if build_pkg is not None:
        mounts += [("ro", str(build_pkg), str(ROOT / "pptutor")),
                   ("ro-try", str(ROOT / "assets"), str(ROOT / "assets"))]
    mounts.append(("rw", str(ipc_dir), str(ipc_dir)))
    args = ["--proc", "/proc", "--dev", "/dev",
            "--perms", "1777", "--size", tmpfs, "--tmpfs", "/dev/shm",
            "--perms", "1777", "--size", tmpfs, "--tmpfs", "/tmp"]
    args += _mount_args(mounts)           # after /tmp: the ipc directory may live under it
    args += ["--perms", "0777", "--size", tmpfs, "--tmpfs", HOME,
             "--ro-bind", str(box / "submission.ipynb"), f"{HOME}/{notebook_name}",
             "--chdir", HOME]
    return args


def prepare_box(box: Path, ipc_dir: Path, notebook_bytes: bytes, uid: int | None = None) -> None:
    """Write the host-side files of a sandbox (notebook copy, passwd, group) into ``box``."""
    box.mkdir(mode=0o755, parents=True, exist_ok=True)
    ipc_dir.mkdir(mode=0o700, parents=True, exist_ok=True)
    (box / "submission.ipynb").write_bytes(notebook_bytes)
    (box / "passwd").write_text(f"student:x:{INNER_UID}:{INNER_UID}:student:{HOME}:/bin/sh\n")
    (box / "group").write_text(f"student:x:{INNER_UID}:\n")
    for name in ("submission.ipynb", "passwd", "group"):
        os.chmod(box / name, 0o644)
    if _running_as_root() and uid is not None:
        os.chown(ipc_dir, uid, uid)


def limit_args(limits: Limits) -> list[str]:
    """``prlimit`` arguments for ``limits`` (process count relative to this uid's current use)."""
    nproc = limits.processes
    if not _running_as_root():
        nproc += _own_process_count(os.getuid())
    mb = 1024 * 1024
    return ["prlimit", f"--as={limits.memory_mb * mb}", f"--nproc={nproc}",
            f"--fsize={limits.file_size_mb * mb}", f"--cpu={limits.cpu_seconds}", "--core=0",
            f"--nofile={limits.open_files}", "--"]


def _dies_with_parent() -> list[str]:
    """``setpriv --pdeathsig KILL``: a kernel outside the sandbox gets SIGKILL when its grading worker dies
    (inside the sandbox bubblewrap's ``--die-with-parent`` does this); nothing where setpriv is missing."""
    return ["setpriv", "--pdeathsig", "KILL", "--"] if shutil.which("setpriv") else []


def kernel_command(box: Path, ipc_dir: Path, build_pkg: Path | None, notebook_name: str,
                   limits: Limits, sandbox: bool = True, grader_id: str = "", uid: int | None = None) -> list[str]:
    """The full command that starts a student kernel (``{connection_file}`` left for the caller).

    As root: ``bwrap`` (mounts, pid/net/ipc/uts namespaces) -> ``setpriv`` (sandbox uid) ->
    ``prlimit`` -> ``bwrap`` (user namespace, uid 1000, no capabilities) -> the kernel.
    As another user: ``prlimit`` -> one unprivileged ``bwrap`` doing all of it -> the kernel.
    """
    kernel = [os.path.abspath(sys.executable), "-I", "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    if not sandbox:     # trusted notebooks: no namespaces, but the kernel still ends with its worker
        return limit_args(limits) + _dies_with_parent() + kernel
    root = _running_as_root()
    outer = (["bwrap"] + _namespaces(root) + _environment(grader_id)
             + sandbox_mounts(box, ipc_dir, build_pkg, notebook_name, limits) + ["--"])
    if root:
        return outer + _inner_user(new_sandbox_uid() if uid is None else uid) + limit_args(limits) \
            + _user_namespace() + kernel
    return limit_args(limits) + outer + kernel


@functools.lru_cache(maxsize=1)
def sandbox_problem() -> str:
    """Why the sandbox cannot start here ("" when it can): missing tools or user namespaces."""
    for tool in ("bwrap", "prlimit") + (("setpriv",) if _running_as_root() else ()):
        if shutil.which(tool) is None:
            hint = " (apt-get install bubblewrap)" if tool == "bwrap" else ""
            return f"{tool} is not installed{hint}"
    box = Path(tempfile.mkdtemp(prefix="pptutor-probe-"))
    try:
        uid = new_sandbox_uid()
        prepare_box(box, box / "ipc", b"{}", uid)
        cmd = kernel_command(box, box / "ipc", None, "probe.ipynb", Limits(), sandbox=True, uid=uid)
        cmd = cmd[:cmd.index("ipykernel_launcher") - 1] + ["-c", f"import os; assert os.getuid() == {INNER_UID}"]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bwrap could not run: {exc}"
    finally:
        shutil.rmtree(box, ignore_errors=True)
    if proc.returncode != 0:
        return "bwrap could not create the namespaces: " + (proc.stderr.strip().splitlines() or ["?"])[-1]
    return ""
