//! DEM loads against the design standards (ISO 19906, Korzhavin, Croasdale, Ralston).
