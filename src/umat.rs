//! Abaqus-compatible `umat_` and `vumat_` entry points.
