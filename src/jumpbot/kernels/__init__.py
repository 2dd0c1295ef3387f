"""Every compiled (numba) kernel of jumpbot, and the constant packs they read.

Modules: :mod:`.chain` (the planar chain's equations of motion, the one Cholesky solve),
:mod:`.impact` (the touchdown impact map), :mod:`.closed_loop` (the tracking right-hand
side: plant, control laws, servo, friction), :mod:`.references` (reference trajectories as
data), :mod:`.dopri` (Dormand-Prince 5(4) with event location) and :mod:`.packs` (the
per-robot constant arrays, built once per robot and kept here, not on the robot).
"""
