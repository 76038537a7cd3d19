"""cableswing's runtime: loads the generated model and integrates it (CVODES, IDAS)."""
import os

# CVODES factorises its Newton matrices (about 100 x 100) with the OpenBLAS that CasADi bundles and loads with its
# LAPACK plugin, on first use; at that size OpenBLAS's threads cost far more than they save (paper-swing n = 12,
# eta = 1e-4 s, 2 s simulated: 1.25 s with its threads, 0.14 s with one). Set here, before the plugin loads;
# a value the user has set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
