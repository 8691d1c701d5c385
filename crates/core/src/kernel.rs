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

/// How the particles are laid out at the start, and the lattice the reference constants
/// are taken from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Packing {
    /// The paper's square (cubic in 3-D) lattice of spacing d0.
    #[default]
    Square,
    /// The triangular lattice (2-D): rows √3/2 a apart, every other one shifted by a/2,
    /// with a = d0 √(2/√3) so that a particle stands for d0² as on the square lattice. A
    /// pressure that pushes pairs apart buckles a square packing (its rows sit on the
    /// crests of the rows under them) and leaves a triangular one stable
    /// (docs/step-map.md).
    Hexagonal,
}

impl Packing {
    /// The distance between neighbouring sites.
    pub fn spacing(self, d0: f64) -> f64 {
        match self {
            Packing::Square => d0,
            Packing::Hexagonal => d0 * (2.0 / 3f64.sqrt()).sqrt(),
        }
    }

    /// The distance between neighbouring rows: d0, or √3/2 a on the triangular lattice.
    pub fn row_spacing(self, d0: f64) -> f64 {
        match self {
            Packing::Square => d0,
            Packing::Hexagonal => 0.75f64.sqrt() * self.spacing(d0),
        }
    }

    /// The site (i, j, k) of the lattice anchored at the origin: on the square lattice
    /// the centre of the d0 cell (i, j, k); on the triangular one row j at (j + ½) √3/2 a,
    /// its sites at (i + ¼ + ½ (j mod 2)) a, so that the sites next to a wall at x = 0 sit
    /// a/4 and 3a/4 from it, alternately.
    pub fn site(self, d0: f64, i: i64, j: i64, k: i64) -> [f64; 3] {
        match self {
            Packing::Square => [
                (i as f64 + 0.5) * d0,
                (j as f64 + 0.5) * d0,
                (k as f64 + 0.5) * d0,
            ],
            Packing::Hexagonal => {
                let a = self.spacing(d0);
                [
                    (i as f64 + 0.25 + 0.5 * j.rem_euclid(2) as f64) * a,
                    // (j + ½) √3/2 a, in the order that has always laid the sites out.
                    (j as f64 + 0.5) * 0.75f64.sqrt() * a,
                    0.0,
                ]
            }
        }
    }

    /// The indices (i, j) of the site of the 2-D lattice nearest to (x, y): the inverse
    /// of [`Packing::site`].
    pub fn index_of(self, d0: f64, x: f64, y: f64) -> (i64, i64) {
        let j = (y / self.row_spacing(d0) - 0.5).round() as i64;
        let shift = match self {
            Packing::Square => 0.5,
            Packing::Hexagonal => 0.25 + 0.5 * j.rem_euclid(2) as f64,
        };
        ((x / self.spacing(d0) - shift).round() as i64, j)
    }

    /// The distances from a site to the other sites within `re` (and a ring more), in
    /// `dim` dimensions (the triangular lattice is 2-D). The square lattice's as d0
    /// √(i² + j² + k²), i outermost: the sums of its constants to the last bit as always.
    pub fn neighbour_distances(self, dim: usize, d0: f64, re: f64) -> Vec<f64> {
        let a = self.spacing(d0);
        let reach = (re / a).ceil() as i64 + 1;
        let depth = if dim == 3 { reach } else { 0 };
        let origin = self.site(d0, 0, 0, 0);
        let mut out = Vec::new();
        for i in -reach..=reach {
            for j in -reach..=reach {
                for k in -depth..=depth {
                    if i == 0 && j == 0 && k == 0 {
                        continue;
                    }
                    out.push(match self {
                        Packing::Square => d0 * ((i * i + j * j + k * k) as f64).sqrt(),
                        Packing::Hexagonal => {
                            let s = self.site(d0, i, j, k);
                            ((s[0] - origin[0]).powi(2) + (s[1] - origin[1]).powi(2)).sqrt()
                        }
                    });
                }
            }
        }
        out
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
        Self::of(Packing::Square, dim, d0, re)
    }

    /// Sums over the sites of `packing` within re of a site.
    pub fn of(packing: Packing, dim: usize, d0: f64, re: f64) -> Self {
        assert!(
            dim == 2 || dim == 3,
            "a lattice in 2 or 3 dimensions, not {dim}"
        );
        let (mut n0, mut w_r2) = (0.0, 0.0);
        for r in packing.neighbour_distances(dim, d0, re) {
            let w = weight(r, re);
            n0 += w;
            w_r2 += w * r * r;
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
        Self::of(Packing::Square, dim, d0, re)
    }

    /// [`KernelSet::in_dimensions`] on the lattice of `packing`.
    pub fn of(packing: Packing, dim: usize, d0: f64, re: [f64; 4]) -> Self {
        let at = |re: f64| LatticeConstants::of(packing, dim, d0, re * d0);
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
