"""CIP-CUP multiphase fluid solver (DESIGN.md §2.1): advection, level set, pressure, viscosity."""
