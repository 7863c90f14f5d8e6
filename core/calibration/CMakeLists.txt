# Layer 'calibration': sources are added by its implementation.
