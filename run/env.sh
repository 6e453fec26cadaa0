# Environment for cipedem on Debian 12 (source this file; docs/architecture.md, Environment).
_cipedem_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PETSC_DIR=/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real
# Debian's h5py picks its MPI build only under mpiexec unless told so.
export H5PY_ALWAYS_USE_MPI=1
# Open MPI refuses root without these; CI and these machines run as root.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Two cores: let a 3-rank test oversubscribe instead of failing, and keep BLAS single-threaded.
export OMPI_MCA_rmaps_base_oversubscribe=1 PRTE_MCA_rmaps_default_mapping_policy=:oversubscribe
# One node: Open MPI's shared-memory path (ob1) instead of probing the UCX/OFI network
# transports at MPI_Init, and a process started without mpiexec (one rank) does not start a
# helper daemon.  MPI_Init: 0.51 -> 0.17 s alone, mpiexec -n 2 0.59 -> 0.40 s (this machine).
# On a cluster with a fast network, unset OMPI_MCA_pml (Open MPI then picks UCX).
export OMPI_MCA_pml=ob1 OMPI_MCA_ess_singleton_isolated=1
# glibc hands every array above 128 kB back to the kernel when it is freed, so the next one
# of that size faults its pages in afresh (on this VM sometimes 10x the cost of writing it):
# the EDEM rebuild allocates a few MB of new arrays every ~13 sub-steps.  Keep freed memory
# up to 256 MB for reuse instead (peer scene, 2 ranks, same invocation: rebuilds 7.3-8.3 ->
# 6.7-7.0 s, loop 23.8-28.2 -> 22.8 s).  The peers the benchmarks run get the same setting.
export MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=268435456
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1
export NUMBA_CACHE_DIR="$_cipedem_root/.numba_cache"
export PATH="$_cipedem_root/.venv/bin:$PATH"
