"""Beyond the paper: crack sensitivities (exact, through the CasADi kernels and left/right
eigenvectors) and crack identification from measured natural frequencies (IPOPT)."""
