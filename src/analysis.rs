//! Flow analysis of solver frames (no rendering dependency): the liquid velocity on a
//! grid, vorticity, and eddy detection and tracking. Filled in by the analysis work.
