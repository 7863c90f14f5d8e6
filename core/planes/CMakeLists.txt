# Layer 'planes': sources are added by its implementation.
