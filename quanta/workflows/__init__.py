"""What users do with scenes beyond one run: sweeps of parameters (``sweep``), calibration against
tests (``calibrate``), run time against error (``study``), the step-factor stress test
(``stability``), benchmarks (``bench``) and the measured pace behind ``quanta plan``'s run-time
estimate (``throughput``). Each imports the others only by their public names; none is imported
by the core at import time."""
