"""Beyond the paper: exact crack sensitivities of frequencies, mode shapes and time responses
(through the generated derivative kernel), crack identification from measured frequencies or a measured
response (IPOPT), and crack sweeps on Dask.

    sensitivity.sensitivity, shape_sensitivity.shape_sensitivity,
    response_sensitivity.response_sensitivity, identify.identify, measured.load_measured,
    sweep.sweep
"""
