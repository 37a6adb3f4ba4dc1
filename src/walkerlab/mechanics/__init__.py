"""Multibody mechanics: code generation (sympy → numba modules) and the dry-friction
(stick–slip) law of a contact point, for kernels (:mod:`walkerlab.mechanics.friction`)."""
