"""Signal processing of measured or computed time histories: spectra, orders, order tracks."""
