//! The MPS weight function and the reference constants n0 and λ0
//! (Koshizuka & Oka 1996; Gotoh & Fredsøe 2000, eqs. 17–19).

/// Weight function (18): `w(r) = re/r − 1` for `0 < r ≤ re`, else 0.
///
/// `r = 0` (two particles on top of each other) would be infinite; it is clamped to a
/// hundredth of `re` so that one bad pair gives a large but finite weight that the
/// collision model and the pressure then push apart, instead of a NaN that ends the run.
#[inline]
pub fn weight(r: f64, re: f64) -> f64 {
    if r >= re {
        0.0
    } else {
        re / r.max(1e-2 * re) - 1.0
    }
}

/// The reference values of one influence radius, taken from a particle at the centre of a
/// perfect square lattice of spacing d0 (not from the actual initial layout).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeConstants {
    /// Influence radius in metres.
    pub re: f64,
    /// Reference particle number density n0 = Σ_{j≠i} w(|r_ij|).
    pub n0: f64,
    /// λ0 = Σ w |r_ij|² / Σ w of the Laplacian model (17), in m².
    pub lambda0: f64,
}

impl LatticeConstants {
    /// Sums over the lattice points `(i d0, j d0)` within `re` of the origin.
    pub fn square_lattice(d0: f64, re: f64) -> Self {
        Self::lattice(2, d0, re)
    }

    /// Sums over the points of the square (`dim` = 2) or cubic (3) lattice of spacing d0
    /// within `re` of the origin.
    pub fn lattice(dim: usize, d0: f64, re: f64) -> Self {
        assert!(
            dim == 2 || dim == 3,
            "a lattice in 2 or 3 dimensions, not {dim}"
        );
        let reach = (re / d0).ceil() as i64 + 1;
        let depth = if dim == 3 { reach } else { 0 };
        let (mut n0, mut w_r2) = (0.0, 0.0);
        for i in -reach..=reach {
            for j in -reach..=reach {
                for k in -depth..=depth {
                    if i == 0 && j == 0 && k == 0 {
                        continue;
                    }
                    let r = d0 * ((i * i + j * j + k * k) as f64).sqrt();
                    let w = weight(r, re);
                    n0 += w;
                    w_r2 += w * r * r;
                }
            }
        }
        Self {
            re,
            n0,
            lambda0: w_r2 / n0,
        }
    }
}

/// The constants of every radius the scheme uses.
#[derive(Clone, Copy, Debug)]
pub struct KernelSet {
    /// Number density and free-surface test (19), (24).
    pub number_density: LatticeConstants,
    /// Pressure gradient (14).
    pub gradient: LatticeConstants,
    /// Viscous Laplacian (16) and concentration (22).
    pub viscous: LatticeConstants,
    /// Laplacian of the pressure Poisson equation (11).
    pub ppe: LatticeConstants,
}

impl KernelSet {
    /// The constants in 2-D.
    pub fn new(
        d0: f64,
        re_number_density: f64,
        re_gradient: f64,
        re_viscous: f64,
        re_ppe: f64,
    ) -> Self {
        Self::in_dimensions(2, d0, [re_number_density, re_gradient, re_viscous, re_ppe])
    }

    /// The constants in `dim` dimensions for the radii (in d0) of the number density,
    /// the gradient, the viscous term and the PPE, in that order.
    pub fn in_dimensions(dim: usize, d0: f64, re: [f64; 4]) -> Self {
        let at = |re: f64| LatticeConstants::lattice(dim, d0, re * d0);
        Self {
            number_density: at(re[0]),
            gradient: at(re[1]),
            viscous: at(re[2]),
            ppe: at(re[3]),
        }
    }

    /// The largest radius: the neighbour lists are built for it.
    pub fn max_re(&self) -> f64 {
        self.number_density
            .re
            .max(self.gradient.re)
            .max(self.viscous.re)
            .max(self.ppe.re)
    }
}
