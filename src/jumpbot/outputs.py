"""Output files and folders that survive a kill, a full disk and a second run.

Two tools; every command that writes goes through one of them.

``atomic_write(path, write_fn)`` -- one file
    ``write_fn(tmp)`` writes the content to ``tmp``, a temporary name beside ``path``
    (``.NAME.tmp-<pid>-<rand>`` in the same folder, keeping NAME's suffix so that
    ``savefig``/``np.savez`` see the right extension); the file is fsynced and moved onto
    ``path`` with :func:`os.replace`. ``path`` therefore holds either its old content or
    the complete new one, never a truncated file. Returns ``path``. On any error the
    temporary file is removed and an :class:`OSError` is raised as a one-line
    :class:`~jumpbot.errors.InputError` ("cannot write PATH: No space left on device;
    PATH is unchanged"). ``atomic_write_text(path, text)`` and
    ``atomic_write_bytes(path, data)`` are the two common cases. A kill between the write
    and the rename leaves ``path`` as it was and a stray ``.NAME.tmp-*`` beside it (safe to
    delete).

``OutputFolder(path, command=..., options=...)`` -- a whole folder, as a context manager::

    with OutputFolder("out/shock", command="shock", options={"quick": True}) as folder:
        folder.write_text("summary.md", text)           # temporary name + os.replace
        folder.write("table.parquet", df.to_parquet)    # write_fn(tmp_path)
        fig.savefig(folder.path("fig.png"))             # or write straight into the stage
    # here out/shock holds exactly the files above plus manifest.json

  * On entry it takes the folder's lock (``fcntl.flock`` on ``.DIR.lock`` beside ``DIR``).
    A second writer on the same folder is refused at once with a one-line InputError
    ("out/shock is being written by another jumpbot run (pid N); ..."). The kernel drops
    an flock when its process dies, so the lock of a killed run never blocks.
  * The folder is built aside, in ``.DIR.tmp-<pid>-<rand>`` (same parent, same file
    system). ``folder.path(name)`` is where ``name`` goes in it; ``write``/``write_text``/
    ``write_bytes``/``write_json`` write there through a temporary name and fsync.
  * On a clean exit it writes ``manifest.json`` (command, options, jumpbot version, git
    commit of the package source when cheaply readable, UTC time, and every file with its
    size and sha256) and swaps the folder in with one atomic exchange of the two names
    (:func:`exchange`: ``renameat2(RENAME_EXCHANGE)`` on Linux, ``renamex_np(RENAME_SWAP)``
    on macOS): ``DIR`` is at every instant a real folder holding the complete old result
    or the complete new one; the old one, now at the stage's name, is then deleted. (The
    first run, with no ``DIR`` yet, renames the stage onto it.) Files of an earlier run
    that this run did not write are gone; a folder never mixes two runs.
  * Where the exchange is not available (another system, or a file system that refuses
    it, e.g. some network file systems) the swap takes two renames, ``DIR`` ->
    ``.DIR.old-<pid>-<rand>`` then stage -> ``DIR``: between them ``DIR`` is missing,
    and a kill there is repaired by :func:`recover` (below).
  * On an exception (a full disk, a failed simulation, Ctrl-C) the stage is deleted and
    ``DIR`` is left exactly as it was; an OSError becomes a one-line InputError.
  * ``folder.final(name)`` is where ``name`` will be once the swap is done.
  * An existing folder is replaced only if it has a ``manifest.json`` (a jumpbot output),
    is empty, or holds only files matching ``replaces=`` (the names older jumpbot versions
    wrote); a folder of other files is refused, never deleted.

Reading a result. ``DIR`` is an ordinary folder: read it, copy it (``cp -r``), delete
it as any other. A reader that must not mix two runs while a writer may be swapping checks
the files it read against ``manifest.json`` (:func:`verify`) and reads again on a mismatch.

Recovery after a kill. A run killed while building leaves a stage folder and ``DIR``
untouched; one killed after the exchange leaves the old result at the stage's name. On the
two-rename path, a run killed between the renames leaves no ``DIR`` but a complete stage
(``manifest.json`` is written into the stage last, before any rename) and/or the old
folder. :func:`recover` repairs that: with a complete stage it finishes the swap, else it
renames the old folder back; then it deletes leftover stage and old folders. The next
writer on the folder calls it under the lock before it starts, and so can any reader
(``recover("out/shock")``, or :func:`read_manifest`, which calls it). :func:`verify`
checks a finished folder against its manifest (sizes and sha256).

Fault injection for tests: the environment variable ``JUMPBOT_OUTPUTS_HOOK`` set to
``POINT:ACTION[,POINT:ACTION]`` makes the writer kill itself (``kill``: SIGKILL, as
``kill -9`` would), pause (``sleep=SECONDS``) or fail as a file system without the
exchange would (``fail``: an OSError EINVAL) at a named point: ``locked`` (lock taken,
nothing written), ``fileN`` (after the N-th file of the stage, e.g. ``file3``), ``built``
(stage complete with its manifest), ``exchange`` (just before the exchange; ``fail`` there
takes the two-rename path), ``renamed_old`` (between the two renames), ``swapped`` (new
folder in place, old not yet deleted) and, in :func:`atomic_write`, ``before_replace``.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import hashlib
import json
import os
import secrets
import shutil
import signal
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path

from ._json import to_jsonable
from .errors import InputError

try:  # POSIX; elsewhere the folder lock is skipped (documented above)
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None

__all__ = ["atomic_write", "atomic_write_text", "atomic_write_bytes", "OutputFolder",
           "recover", "verify", "read_manifest", "MANIFEST", "git_commit", "FolderLock",
           "manifest_record", "exchange"]

MANIFEST = "manifest.json"
HOOK_ENV = "JUMPBOT_OUTPUTS_HOOK"


# --------------------------------------------------------------------------------------
# test hook
# --------------------------------------------------------------------------------------

def _hook(point: str) -> None:
    spec = os.environ.get(HOOK_ENV)
    if not spec:
        return
    for item in spec.split(","):
        name, _, action = item.strip().partition(":")
        if name != point:
            continue
        if action == "kill":
            sys.stdout.flush()
            sys.stderr.flush()
            os.kill(os.getpid(), signal.SIGKILL)
            time.sleep(10)  # pragma: no cover - the signal arrives first
        elif action.startswith("sleep="):
            print(f"[jumpbot outputs] hook: paused at {point}", file=sys.stderr, flush=True)
            time.sleep(float(action[len("sleep="):]))
        elif action == "fail":
            raise OSError(errno.EINVAL, f"{os.strerror(errno.EINVAL)} (test hook at {point})")


# --------------------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------------------

def _fsync_dir(path: Path) -> None:
    """fsync a directory (makes a rename in it durable); ignored where unsupported."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _token() -> str:
    return f"{os.getpid()}-{secrets.token_hex(4)}"


def _one_line(exc: OSError, target: Path, unchanged: str, stage: Path | None = None
              ) -> InputError:
    why = exc.strerror or str(exc) or type(exc).__name__
    name = getattr(exc, "filename", None)
    if name and stage is not None and str(name).startswith(str(stage) + os.sep):
        name = os.path.relpath(name, stage)  # the file's name inside the folder
    where = f" ({name})" if name else ""
    msg = f"cannot write {target}: {why}{where}; {unchanged}"
    return InputError(" ".join(msg.split()))


def _rmtree(path: Path) -> None:
    if os.path.islink(path):  # a symlinked folder that was swapped out: the link goes
        with contextlib.suppress(OSError):
            os.unlink(path)
        return
    shutil.rmtree(path, ignore_errors=True)


# --------------------------------------------------------------------------------------
# atomic exchange of two names
# --------------------------------------------------------------------------------------

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2          # Linux <linux/fs.h>
_RENAME_SWAP = 2              # macOS <stdio.h>
_SYS_RENAMEAT2 = {"x86_64": 316, "amd64": 316, "aarch64": 276, "arm64": 276}
# errors that mean "this system or file system has no exchange": take the two renames
_UNSUPPORTED = {errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV}
_exchange_fn: list = []       # the C function, looked up once ([None]: none)


def _exchange_function():
    """The C call that exchanges two paths (bytes, bytes) -> 0 or -1, or None where none."""
    if not _exchange_fn:
        _exchange_fn.append(_find_exchange())
    return _exchange_fn[0]


def _find_exchange():
    try:
        import ctypes
        import platform

        libc = ctypes.CDLL(None, use_errno=True)
        cint, cstr, cuint = ctypes.c_int, ctypes.c_char_p, ctypes.c_uint
        machine = platform.machine().lower()
        if sys.platform.startswith("linux") and hasattr(libc, "renameat2"):  # glibc >= 2.28
            c = libc.renameat2
            c.argtypes = [cint, cstr, cint, cstr, cuint]

            def fn(a, b):
                return c(_AT_FDCWD, a, _AT_FDCWD, b, _RENAME_EXCHANGE)
        elif sys.platform.startswith("linux") and machine in _SYS_RENAMEAT2:  # other libcs
            c, nr = libc.syscall, _SYS_RENAMEAT2[machine]
            c.argtypes = [ctypes.c_long, cint, cstr, cint, cstr, cuint]

            def fn(a, b):
                return c(nr, _AT_FDCWD, a, _AT_FDCWD, b, _RENAME_EXCHANGE)
        elif sys.platform == "darwin" and hasattr(libc, "renamex_np"):  # macOS >= 10.12
            c = libc.renamex_np
            c.argtypes = [cstr, cstr, cuint]

            def fn(a, b):
                return c(a, b, _RENAME_SWAP)
        else:
            return None
        return fn
    except (OSError, AttributeError, ImportError):  # pragma: no cover
        return None


def exchange(a, b) -> bool:
    """Exchange the names ``a`` and ``b`` (both exist) in one atomic step.

    Returns True when done, False where the system or the file system has no atomic
    exchange (then nothing changed); any other failure raises the :class:`OSError`. Linux:
    ``renameat2(RENAME_EXCHANGE)`` (kernel 3.15; ext4, xfs, btrfs, tmpfs and others);
    macOS: ``renamex_np(RENAME_SWAP)`` (APFS, HFS+).
    """
    fn = _exchange_function()
    if fn is None:
        return False
    import ctypes

    if fn(os.fsencode(a), os.fsencode(b)) == 0:
        return True
    err = ctypes.get_errno()
    if err in _UNSUPPORTED:
        return False
    raise OSError(err, os.strerror(err), str(a), None, str(b))


# --------------------------------------------------------------------------------------
# single files
# --------------------------------------------------------------------------------------

def atomic_write(path, write_fn: Callable[[Path], object], *, fsync: bool = True) -> Path:
    """Write one file so that ``path`` holds its old content or the complete new one.

    ``write_fn(tmp)`` must write the whole content to the path ``tmp`` (same folder and
    suffix as ``path``); it is then fsynced and renamed onto ``path``. The folder must
    exist. Returns ``path`` (a :class:`~pathlib.Path`). An OSError (a full disk, no
    permission, ``path`` a folder) removes the temporary file and raises a one-line
    :class:`~jumpbot.errors.InputError`; other exceptions propagate after the clean-up.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"cannot write {path}: it is a folder, not a file")
    if not path.parent.is_dir():
        raise InputError(f"cannot write {path}: the folder {path.parent} does not exist")
    existed = path.exists()
    try:
        _replace_file(path, write_fn, fsync)
    except OSError as exc:
        unchanged = f"{path} is unchanged" if existed else f"{path} was not created"
        raise _one_line(exc, path, unchanged) from exc
    return path


def _replace_file(path: Path, write_fn, fsync: bool = True) -> None:
    """The work of :func:`atomic_write`; an OSError propagates as it is."""
    tmp = path.with_name(f".{path.stem}.tmp-{_token()}{path.suffix}")
    try:
        write_fn(tmp)
        if fsync:
            _fsync_file(tmp)
        _hook("before_replace")
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    if fsync:
        _fsync_dir(path.parent)


def atomic_write_text(path, text: str, *, encoding: str = "utf-8") -> Path:
    """:func:`atomic_write` of a text."""
    return atomic_write(path, lambda p: Path(p).write_text(text, encoding=encoding))


def atomic_write_bytes(path, data: bytes) -> Path:
    """:func:`atomic_write` of bytes."""
    return atomic_write(path, lambda p: Path(p).write_bytes(data))


# --------------------------------------------------------------------------------------
# the lock
# --------------------------------------------------------------------------------------

def _lock_path(target: Path) -> Path:
    return target.parent / f".{target.name}.lock"


def _holder(lock: Path) -> str:
    try:
        pid = lock.read_text().strip()
    except OSError:
        pid = ""
    return f"pid {pid}" if pid.isdigit() else "pid unknown"


class FolderLock:
    """An exclusive, non-blocking flock on ``.DIR.lock`` beside the folder's resolved path
    (symlinks followed); the file goes when it is released.

    After locking, the file is checked to be the one still at the path (a releasing
    holder unlinks it): otherwise the lock is taken again on the new file.
    """

    def __init__(self, target: Path, shown: Path | None = None):
        self.target = target
        self.shown = shown or target
        # the resolved path: two writers through a symlink and its target (or a symlinked
        # parent folder) take the same lock
        self.path = _lock_path(Path(os.path.realpath(target)))
        self.fd: int | None = None

    def acquire(self) -> None:
        if fcntl is None:  # pragma: no cover
            return
        for _ in range(50):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise InputError(
                        f"{self.shown} is being written by another jumpbot run "
                        f"({_holder(self.path)}); wait for it to finish or choose another "
                        "output folder") from None
                return  # a file system without flock: go on unlocked
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the holder released and removed it between open and flock
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            self.fd = fd
            return
        raise InputError(f"{self.shown}: could not take the lock {self.path}")  # pragma: no cover

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(OSError):
            self.path.unlink()
        os.close(self.fd)  # closing drops the flock
        self.fd = None

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc):
        self.release()


# --------------------------------------------------------------------------------------
# manifest, verification, recovery
# --------------------------------------------------------------------------------------

def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _files_of(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST)


def git_commit(start=None) -> str | None:
    """The git commit of the jumpbot source tree, read from ``.git`` (None if not a checkout).

    Reads ``.git/HEAD`` and the ref it names (loose or packed; worktrees too) in the first
    folder above ``start`` (default: this package) that has a ``.git``; runs no program.
    """
    try:
        here = Path(start or __file__).resolve()
        here = here if here.is_dir() else here.parent
        for d in (here, *here.parents):
            git = d / ".git"
            if git.is_file():  # a worktree: "gitdir: PATH"
                text = git.read_text().strip()
                if not text.startswith("gitdir:"):
                    return None
                git = (d / text.split(":", 1)[1].strip()).resolve()
            if not git.is_dir():
                continue
            head = (git / "HEAD").read_text().strip()
            if not head.startswith("ref:"):
                return head or None
            ref = head.split(":", 1)[1].strip()
            common = git
            if (git / "commondir").is_file():
                common = (git / (git / "commondir").read_text().strip()).resolve()
            for base in (git, common):
                if (base / ref).is_file():
                    return (base / ref).read_text().strip() or None
            packed = common / "packed-refs"
            if packed.is_file():
                for line in packed.read_text().splitlines():
                    if line.endswith(" " + ref):
                        return line.split()[0]
            return None
    except (OSError, UnicodeDecodeError):
        return None
    return None


def manifest_record(folder: Path, command: str, options: Mapping) -> dict:
    """The manifest record of an output folder (``MANIFEST``): the command and its options,
    the jumpbot version and git commit, when and by which process it was made, and each
    file's name, size and sha256."""
    from . import __version__

    return {
        "command": command,
        "options": to_jsonable(dict(options)),
        "jumpbot_version": __version__,
        "git_commit": git_commit(),
        "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ"),
        "pid": os.getpid(),
        "files": [{"name": p.relative_to(folder).as_posix(), "size": p.stat().st_size,
                   "sha256": _sha256(p)} for p in _files_of(folder)],
    }


def verify(folder, *, checksums: bool = True) -> list[str]:
    """Problems of a finished folder against its ``manifest.json`` (an empty list: all good).

    Checks that the manifest exists and parses, that every file it lists exists with its
    size (and sha256 when ``checksums``) and that the folder holds no other file.
    """
    folder = Path(folder)
    try:
        man = json.loads((folder / MANIFEST).read_text())
        listed = {f["name"]: f for f in man["files"]}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return [f"{folder / MANIFEST}: missing or unreadable ({exc})"]
    problems = []
    present = {p.relative_to(folder).as_posix() for p in _files_of(folder)}
    for name in sorted(present - set(listed)):
        problems.append(f"{name}: not in the manifest")
    for name, f in listed.items():
        p = folder / name
        if name not in present:
            problems.append(f"{name}: missing")
        elif p.stat().st_size != f["size"]:
            problems.append(f"{name}: {p.stat().st_size} bytes, the manifest says {f['size']}")
        elif checksums and _sha256(p) != f["sha256"]:
            problems.append(f"{name}: sha256 differs from the manifest")
    return problems


def _siblings(target: Path, kind: str) -> list[Path]:
    parent = target.parent
    if not parent.is_dir():
        return []
    prefix = f".{target.name}.{kind}-"
    return sorted(p for p in parent.iterdir() if p.name.startswith(prefix) and p.is_dir())


def _complete(stage: Path) -> bool:
    return (stage / MANIFEST).is_file() and not verify(stage, checksums=False)


def _recover_locked(target: Path) -> str | None:
    """Repair ``target`` after a killed run (the caller holds the lock); what was done."""
    done = None
    stages, olds = _siblings(target, "tmp"), _siblings(target, "old")
    if not target.exists():
        complete = [s for s in stages if _complete(s)]
        if complete:  # killed between the renames with the new folder complete: finish
            newest = max(complete, key=lambda s: (s / MANIFEST).stat().st_mtime)
            os.rename(newest, target)
            done = f"finished the swap of a killed run ({newest.name})"
        elif olds:  # no complete new folder: put the old one back
            newest = max(olds, key=lambda s: s.stat().st_mtime)
            os.rename(newest, target)
            done = f"restored the previous folder ({newest.name})"
        if done:
            _fsync_dir(target.parent)
    for leftover in _siblings(target, "tmp") + _siblings(target, "old"):
        _rmtree(leftover)
    return done


def recover(path) -> str | None:
    """Repair a folder left by a run killed mid-swap; returns what was done (None: nothing).

    Takes the folder's lock (a one-line InputError while another run writes it), then:
    if ``path`` is missing and a complete staged folder exists, finishes that swap; else
    if the previous folder was renamed aside, renames it back. Leftover staged and old
    folders are deleted.
    """
    shown = Path(path)
    target = Path(os.path.abspath(path))
    if not target.parent.is_dir():
        return None
    with FolderLock(target, shown):
        return _recover_locked(target)


def read_manifest(path) -> dict:
    """The ``manifest.json`` of a finished folder (after :func:`recover`)."""
    target = Path(path)
    recover(target)
    try:
        return json.loads((target / MANIFEST).read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"{target}: no readable {MANIFEST} ({exc.__class__.__name__}): not "
                         "a finished jumpbot output folder") from None


# --------------------------------------------------------------------------------------
# whole folders
# --------------------------------------------------------------------------------------

class OutputFolder:
    """Build an output folder aside and swap it in on success (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The folder to (re)place. Its parent is created if missing.
    command : str
        The command that writes it (recorded in the manifest).
    options : mapping
        The options of the run (recorded in the manifest; numpy values are fine).
    replaces : tuple of glob patterns
        File names an older jumpbot run (before manifests) wrote there. An existing folder
        without ``manifest.json`` is replaced only if it is empty or every file in it
        matches one of these; otherwise the run is refused (one line), so that an
        ``--out`` pointing at a folder of other files never deletes them.
    """

    def __init__(self, path, command: str, options: Mapping | None = None,
                 replaces: tuple[str, ...] = ()):
        self.shown = Path(path)
        self.target = Path(os.path.abspath(path))
        self.replaces = tuple(replaces)
        self.command = str(command)
        self.options = dict(options or {})
        self.stage: Path | None = None
        self.manifest: dict | None = None
        self._lock: FolderLock | None = None
        self._count = 0

    # -- entering: lock, recover, stage ---------------------------------------------
    def __enter__(self) -> OutputFolder:
        t = self.target
        if t.parent == t:
            raise InputError(f"cannot write {self.shown}: the root folder cannot be an output "
                             "folder")
        if t.exists() and not t.is_dir():
            raise InputError(f"cannot write {self.shown}: it is a file, not a folder")
        self._check_replaceable()
        try:
            t.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _one_line(exc, self.shown, "nothing was written") from exc
        lock = FolderLock(t, self.shown)
        lock.acquire()
        try:
            _recover_locked(t)
            stage = t.parent / f".{t.name}.tmp-{_token()}"
            stage.mkdir()
        except OSError as exc:
            lock.release()
            raise _one_line(exc, self.shown, "nothing was written") from exc
        except BaseException:
            lock.release()
            raise
        self._lock, self.stage = lock, stage
        _hook("locked")
        return self

    def _check_replaceable(self) -> None:
        """Refuse to replace a folder that holds files no jumpbot run wrote."""
        t = self.target
        if not t.is_dir() or (t / MANIFEST).is_file():
            return
        foreign = [p.name for p in t.iterdir()
                   if not (p.is_file() and any(p.match(g) for g in self.replaces))]
        if foreign:
            shown = ", ".join(sorted(foreign)[:3]) + (", ..." if len(foreign) > 3 else "")
            raise InputError(
                f"cannot write {self.shown}: the folder exists and holds files that are not "
                f"jumpbot {self.command} outputs ({shown}) and no {MANIFEST}; the whole folder "
                "is replaced on each run, so remove it or choose another output folder")

    # -- writing --------------------------------------------------------------------
    def path(self, name: str) -> Path:
        """Where ``name`` (a relative path) goes in the staged folder; its folders exist."""
        if self.stage is None:
            raise InputError("OutputFolder.path: use the folder inside its 'with' block")
        rel = Path(name)
        if rel.is_absolute() or ".." in rel.parts or not rel.parts or name == MANIFEST:
            raise InputError(f"output file name {name!r}: must be a relative path inside the "
                             f"folder, not {MANIFEST}")
        p = self.stage / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def final(self, name: str) -> Path:
        """Where ``name`` will be once the folder is swapped in (as the path was given)."""
        return self.shown / name

    def write(self, name: str, write_fn: Callable[[Path], object]) -> Path:
        """``write_fn(tmp)`` writes ``name`` through a temporary name; returns its final path."""
        p = self.path(name)
        try:
            _replace_file(p, write_fn)
        except OSError as exc:
            exc.filename = name  # name the file, not its temporary name in the stage
            raise
        self._count += 1
        _hook(f"file{self._count}")
        return self.final(name)

    def write_text(self, name: str, text: str) -> Path:
        return self.write(name, lambda p: Path(p).write_text(text, encoding="utf-8"))

    def write_bytes(self, name: str, data: bytes) -> Path:
        return self.write(name, lambda p: Path(p).write_bytes(data))

    def write_json(self, name: str, data) -> Path:
        """Strict JSON (nan and inf as null), indented."""
        text = json.dumps(to_jsonable(data), indent=2, allow_nan=False)
        return self.write_text(name, text + "\n")

    # -- leaving: manifest and swap, or clean-up -------------------------------------
    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None:
                self._finish()
            else:
                _rmtree(self.stage)
                if isinstance(exc, OSError):
                    raise _one_line(exc, self.shown, self._unchanged(), self.stage) from exc
        finally:
            if self._lock is not None:
                self._lock.release()
                self._lock = None
        return False

    def _unchanged(self) -> str:
        return (f"the previous {self.shown} is unchanged" if self.target.exists()
                else f"{self.shown} was not created")

    def _finish(self) -> None:
        t, stage = self.target, self.stage
        try:
            man = manifest_record(stage, self.command, self.options)
            _replace_file(stage / MANIFEST,
                          lambda p: Path(p).write_text(json.dumps(man, indent=2) + "\n"))
            _fsync_dir(stage)
            _hook("built")
            old = None
            if t.exists() or t.is_symlink():
                old = self._swap(t, stage)
            else:  # the first run: nothing to replace
                os.rename(stage, t)
            _fsync_dir(t.parent)
            _hook("swapped")
        except OSError as exc:
            _rmtree(stage)
            raise _one_line(exc, self.shown, self._unchanged(), self.stage) from exc
        except BaseException:
            _rmtree(stage)
            raise
        if old is not None:
            _rmtree(old)
        self.manifest = man

    @staticmethod
    def _swap(t: Path, stage: Path) -> Path:
        """Put the complete ``stage`` at ``t`` in place of the folder there; returns where
        the old folder now is (to be deleted)."""
        try:
            _hook("exchange")
            if exchange(stage, t):  # one atomic step: t is never missing
                return stage
        except OSError as exc:
            if exc.errno not in _UNSUPPORTED:
                raise
        old = t.parent / f".{t.name}.old-{_token()}"  # two renames, repaired by recover()
        os.rename(t, old)
        _hook("renamed_old")
        try:
            os.rename(stage, t)
        except OSError:
            os.rename(old, t)  # put the old folder back before reporting
            raise
        return old
