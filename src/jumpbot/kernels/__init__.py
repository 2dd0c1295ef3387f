"""Every compiled (numba) kernel of jumpbot, and the constant packs they read.

Modules: :mod:`.chain` (the planar chain's equations of motion, the one Cholesky solve),
:mod:`.impact` (the touchdown impact map), :mod:`.closed_loop` (the tracking right-hand
side: plant, control laws, servo, friction), :mod:`.references` (reference trajectories as
data), :mod:`.dopri` (Dormand-Prince 5(4) with event location) and :mod:`.packs` (the
per-robot constant arrays, built once per robot and kept here, not on the robot).
"""

import hashlib
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def sources_digest(folder: Path = _HERE) -> bytes:
    """sha256 of every kernel module's source (``kernels/*.py``), in name order."""
    h = hashlib.sha256()
    for p in sorted(folder.glob("*.py")):
        h.update(p.name.encode() + b"\0" + p.read_bytes() + b"\0")
    return h.digest()


def _salt_numba_cache() -> None:
    """Make numba's on-disk cache of every kernel depend on all the kernel sources.

    numba stamps a cached function with the hash of its own file only, so a kernel that
    calls into another file (the closed loop into the reference laws, the chain terms)
    would keep running its old compiled code after that file changed. Here the kernels'
X
    classes, extended; other packages' caching is untouched).
    """
    try:
        from numba.core import caching
        impl = caching.CacheImpl
        bases = list(impl._locator_classes)
    except (ImportError, AttributeError):  # pragma: no cover - a numba without them
        return
    if getattr(impl, "_jumpbot_salted", False):
        return
    digest = sources_digest()

    def salted(base):
        class Salted(base):
            def get_source_stamp(self):
                return (super().get_source_stamp(), digest)

            @classmethod
            def from_function(cls, py_func, py_file):
                if Path(py_file).resolve().parent != _HERE:
                    return None
                return super().from_function(py_func, py_file)

        Salted.__name__ = Salted.__qualname__ = "Jumpbot" + base.__name__
        return Salted

    impl._locator_classes = [salted(b) for b in bases] + bases
    impl._jumpbot_salted = True


_salt_numba_cache()
