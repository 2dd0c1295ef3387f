"""numba's on-disk cache of the kernels is invalidated by a change to any kernel source.

numba stamps a cached function with its own file's hash only; a kernel that calls into
another file (the closed loop into the reference laws) would otherwise keep stale code.
"""

import shutil

import jumpbot  # noqa: F401  (installs the salted cache locators)
from jumpbot import kernels
from jumpbot.kernels import chain, closed_loop, dopri, references


def test_every_kernel_cache_is_stamped_with_all_the_kernel_sources():
    digest = kernels.sources_digest()
    for fn in (closed_loop.rhs, references.law, chain.chain_terms, dopri.dense):
        locator = fn._cache._impl.locator
        assert type(locator).__name__.startswith("Jumpbot")
        assert locator.get_source_stamp()[1] == digest


def test_the_digest_changes_with_any_kernel_file(tmp_path):
    copy = tmp_path / "kernels"
    shutil.copytree(kernels.sources_digest.__globals__["_HERE"], copy,
                    ignore=shutil.ignore_patterns("__pycache__"))
    before = kernels.sources_digest(copy)
    assert before == kernels.sources_digest()
    p = copy / "references.py"
    p.write_text(p.read_text().replace("ad[i] = d * sddv", "ad[i] = -d * sddv"))
    assert kernels.sources_digest(copy) != before
