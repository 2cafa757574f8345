"""Pure numpy kernels on ``(N, 2)`` float64 arrays: paths, flattening, frames, fitting."""
