//! Eddy tracking across frames, the paper's names A, A', B, B', and `eddies.csv`.

use super::eddies::Eddy;
use anyhow::Context;
use glam::DVec2;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// The parameters of [`EddyTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerParams {
    /// The symmetry axis x = x_axis (m): the hopper centre, 0.77 m in the paper.
    pub x_axis: f64,
    /// The farthest an eddy may move between two successive frames and keep its id (m).
    /// Default 0.05 m (5 d0): the paper's eddies drift at a few cm/s, so between frames a
    /// few hundredths of a second apart they move well under this, while distinct eddies
    /// of one sense are further apart than this.
    pub max_match_distance: f64,
    /// How far the mirror image (2·x_axis − x, y) of a left eddy may be from a right eddy
    /// for the two to count as a symmetric pair (m). Default 0.1 m: the dumped flow is
    /// symmetric up to particle noise, which shifts centres by a few cm at most.
    pub pair_tolerance: f64,
    /// A pair is named only if both of its eddies turn at least this fraction of a
    /// reference circulation: for A/A' the strongest eddy of the frame, for B/B' the weaker
    /// of A and A'. Default 0.25: the pairs the paper names carry the dump's circulation,
    /// while particle noise leaves many small, weak vortices.
    pub min_strength_fraction: f64,
    /// A pair is named only once both eddies have been tracked for this many frames.
    /// Default 5 (0.05 s at the default output interval): vortices shed for an instant at
    /// the hopper walls are not the paper's eddies; a named pair is one that lasts.
    pub min_frames: usize,
    /// An eddy missed in up to this many frames keeps its id when it is found again.
    /// Default 3: detection near the threshold flickers for a frame or two.
    pub max_gap_frames: usize,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            x_axis: 0.77,
            max_match_distance: 0.05,
            pair_tolerance: 0.1,
            min_strength_fraction: 0.25,
            min_frames: 5,
            max_gap_frames: 3,
        }
    }
}

/// An eddy with its persistent id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackedEddy {
    pub id: u64,
    pub eddy: Eddy,
}

/// The tracked eddies of one frame, sorted as [`detect_eddies`] gave them.
///
/// [`detect_eddies`]: super::detect_eddies
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedFrame {
    pub time: f64,
    pub eddies: Vec<TrackedEddy>,
}

/// The named eddies of one frame (see [`EddyTracker::named`]).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedFrame<'a> {
    pub time: f64,
    /// (name, eddy), in the order A, A', B, B' of those present.
    pub eddies: Vec<(&'static str, &'a Eddy)>,
}

/// The names of the paper, in order: the first pair, then the second.
const NAMES: [&str; 4] = ["A", "A'", "B", "B'"];

/// Tracks eddies across frames and names them as the paper does.
///
/// Matching: each eddy of a new frame takes the id of the nearest eddy of the same sense in
/// the previous frame within `max_match_distance`; pairs are assigned one-to-one, closest
/// first (a global greedy match, so two eddies never share an id and the result does not
/// depend on the order eddies are listed in). An unmatched eddy gets a new id. Only the
/// previous frame is looked at, so an eddy missing from one frame comes back as new.
///
/// Naming (names stick to ids, so they hold for every frame of that eddy, earlier ones
/// too): the first frame with a symmetric pair — an eddy left of the axis and one of the
/// opposite sense right of it whose mirror images are within `pair_tolerance` — names it
/// A (left) and A' (right). If several pairs qualify, the strongest (largest smaller |Γ|)
/// wins, as the primary eddies are the strongest structures. After that, the first
/// symmetric pair of unnamed eddies that lies nearer the axis than A and A' in a frame
/// where both still exist is named B (left) and B'. Nothing else is named.
///
/// A name whose eddy the tracker has lost for good (unseen for more than `max_gap_frames`
/// frames, so its id can no longer be matched) while its partner lives passes on to the
/// unnamed, lasting eddy that mirrors the partner by the same tests as the naming (the
/// partner's opposite sense, within `pair_tolerance` of its mirror image, at least
/// `min_strength_fraction` of its |Γ|; for B or B', between A/A′ and the axis): the paper
/// names its eddies by where they stand in a snapshot, and a detection whose centre jumps
/// further than the matching distance in one frame is still the same eddy.
#[derive(Clone, Debug)]
pub struct EddyTracker {
    params: TrackerParams,
    frames: Vec<TrackedFrame>,
    next_id: u64,
    /// id → name, for every id that has carried one.
    names: BTreeMap<u64, &'static str>,
    /// id → the first frame index in which it carries its name: 0 for a pair named when
    /// it appeared (the name holds for the eddy's earlier frames too), the frame after its
    /// predecessor was last seen for a successor (so two eddies never share a name).
    named_from: BTreeMap<u64, usize>,
    /// name → the id that carries it now.
    current: BTreeMap<&'static str, u64>,
    /// id → number of frames it has been seen in.
    age: BTreeMap<u64, usize>,
    /// id → (index of the last frame it was seen in, the eddy then).
    last_seen: BTreeMap<u64, (usize, Eddy)>,
}

impl EddyTracker {
    pub fn new(params: TrackerParams) -> Self {
        Self {
            params,
            frames: Vec::new(),
            next_id: 0,
            names: BTreeMap::new(),
            current: BTreeMap::new(),
            named_from: BTreeMap::new(),
            age: BTreeMap::new(),
            last_seen: BTreeMap::new(),
        }
    }

    pub fn params(&self) -> &TrackerParams {
        &self.params
    }

    /// Adds the eddies of the next frame (times should increase) and returns it tracked.
    pub fn push(&mut self, time: f64, eddies: Vec<Eddy>) -> &TrackedFrame {
        let ids = self.match_to_previous(&eddies);
        let tracked: Vec<TrackedEddy> = ids
            .into_iter()
            .zip(eddies)
            .map(|(id, eddy)| TrackedEddy { id, eddy })
            .collect();
        let index = self.frames.len();
        for t in &tracked {
            *self.age.entry(t.id).or_insert(0) += 1;
            self.last_seen.insert(t.id, (index, t.eddy));
        }
        self.pass_on_lost_names(&tracked, index);
        self.name_pairs(&tracked);
        self.frames.push(TrackedFrame {
            time,
            eddies: tracked,
        });
        self.frames.last().expect("just pushed")
    }

    /// Every frame pushed so far.
    pub fn frames(&self) -> &[TrackedFrame] {
        &self.frames
    }

    /// The name of an id, if it has one (from the frame it took it on: [`Self::name_in`]).
    pub fn name_of(&self, id: u64) -> Option<&'static str> {
        self.names.get(&id).copied()
    }

    /// The name an id carries in the frame of index `frame`: a successor's name holds from
    /// the frame after its predecessor was last seen, not in the frames the two shared.
    pub fn name_in(&self, id: u64, frame: usize) -> Option<&'static str> {
        let from = self.named_from.get(&id).copied().unwrap_or(0);
        self.name_of(id).filter(|_| frame >= from)
    }

    /// The id that carries a name now, if any eddy has been given it.
    pub fn id_of(&self, name: &str) -> Option<u64> {
        self.current.get(name).copied()
    }

    fn give_name(&mut self, id: u64, name: &'static str) {
        if let Some(&before) = self.current.get(name) {
            // A successor: the name is its own from the frame after the lost one's last.
            let last = self.last_seen.get(&before).map_or(0, |(seen, _)| seen + 1);
            self.named_from.insert(id, last);
        }
        self.names.insert(id, name);
        self.current.insert(name, id);
    }

    /// Per frame, the named eddies present: (name, eddy) in the order A, A', B, B'.
    pub fn named(&self) -> Vec<NamedFrame<'_>> {
        self.frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let mut eddies: Vec<(&'static str, &Eddy)> = f
                    .eddies
                    .iter()
                    .filter_map(|t| self.name_in(t.id, k).map(|n| (n, &t.eddy)))
                    .collect();
                eddies.sort_by_key(|(n, _)| NAMES.iter().position(|m| m == n));
                NamedFrame {
                    time: f.time,
                    eddies,
                }
            })
            .collect()
    }

    /// The id of each new eddy: its match in the previous frame, or a fresh one.
    fn match_to_previous(&mut self, eddies: &[Eddy]) -> Vec<u64> {
        let mut ids: Vec<Option<u64>> = vec![None; eddies.len()];
        // Candidates: every id seen in the last `max_gap_frames` frames, at its last
        // position, so that an eddy missed for a frame or two keeps its id. An eddy may
        // move up to the larger of the matching distance and its own radius: a growing
        // eddy's centroid jumps when fragments join it.
        let now = self.frames.len();
        let mut candidates: Vec<(f64, usize, u64)> = Vec::new();
        for (c, e) in eddies.iter().enumerate() {
            for (&id, (seen, last)) in &self.last_seen {
                if seen + self.params.max_gap_frames + 1 < now {
                    continue;
                }
                let d = e.centre.distance(last.centre);
                let reach = self.params.max_match_distance.max(last.radius);
                if last.rotation == e.rotation && d <= reach {
                    candidates.push((d, c, id));
                }
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut taken = std::collections::BTreeSet::new();
        for (_, c, id) in candidates {
            if ids[c].is_none() && !taken.contains(&id) {
                ids[c] = Some(id);
                taken.insert(id);
            }
        }
        ids.into_iter()
            .map(|id| {
                id.unwrap_or_else(|| {
                    self.next_id += 1;
                    self.next_id - 1
                })
            })
            .collect()
    }

    /// Names A/A' and then B/B' when their pairs appear in this frame.
    fn name_pairs(&mut self, frame: &[TrackedEddy]) {
        let strongest = frame
            .iter()
            .map(|t| t.eddy.circulation.abs())
            .fold(0.0, f64::max);
        let f = self.params.min_strength_fraction;
        if self.id_of("A").is_none()
            && let Some((l, r)) = self.best_pair(frame, |_| true, |_| true, f * strongest, None)
        {
            self.give_name(l, "A");
            self.give_name(r, "A'");
        }
        if self.id_of("B").is_none() {
            let find = |name: &str| {
                let id = self.id_of(name)?;
                frame.iter().find(|t| t.id == id).map(|t| &t.eddy)
            };
            // B/B' form while A/A' still exist, between them and the axis.
            if let (Some(a_left), Some(a_right)) = (find("A"), find("A'"))
                && let Some((l, r)) = self.best_pair(
                    frame,
                    |t| t.eddy.centre.x > a_left.centre.x,
                    |t| t.eddy.centre.x < a_right.centre.x,
                    f * a_left.circulation.abs().min(a_right.circulation.abs()),
                    None,
                )
            {
                self.give_name(l, "B");
                self.give_name(r, "B'");
            }
        }
    }

    /// Passes each name whose eddy is lost for good to its successor (see [`EddyTracker`]),
    /// `index` being this frame's.
    fn pass_on_lost_names(&mut self, frame: &[TrackedEddy], index: usize) {
        let in_frame = |id: Option<u64>| frame.iter().find(|t| Some(t.id) == id).map(|t| t.eddy);
        let max_gap = self.params.max_gap_frames;
        let f = self.params.min_strength_fraction;
        for (left, right) in [("A", "A'"), ("B", "B'")] {
            let (Some(l), Some(r)) = (self.id_of(left), self.id_of(right)) else {
                continue;
            };
            // B and B' stand between A/A′ and the axis.
            let (a_left, a_right) = if left == "B" {
                let (Some(a), Some(a2)) = (in_frame(self.id_of("A")), in_frame(self.id_of("A'")))
                else {
                    continue;
                };
                (a.centre.x, a2.centre.x)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            let inside = |t: &TrackedEddy| t.eddy.centre.x > a_left && t.eddy.centre.x < a_right;
            let lost = |id: u64| {
                self.last_seen
                    .get(&id)
                    .is_some_and(|(seen, _)| seen + max_gap + 1 < index)
            };
            let successor = match (in_frame(Some(l)), in_frame(Some(r))) {
                (None, Some(partner)) if lost(l) => self
                    .best_pair(
                        frame,
                        inside,
                        |t| t.id == r,
                        f * partner.circulation.abs(),
                        Some(r),
                    )
                    .map(|(id, _)| (id, left)),
                (Some(partner), None) if lost(r) => self
                    .best_pair(
                        frame,
                        |t| t.id == l,
                        inside,
                        f * partner.circulation.abs(),
                        Some(l),
                    )
                    .map(|(_, id)| (id, right)),
                _ => None,
            };
            if let Some((id, name)) = successor {
                self.give_name(id, name);
            }
        }
    }

    /// The strongest symmetric pair of unnamed eddies (left id, right id), the left one
    /// passing `left_ok` and the right one `right_ok`, both turning at least `min_strength`;
    /// `partner`, a named id, may stand in the pair too (a successor's partner).
    fn best_pair(
        &self,
        frame: &[TrackedEddy],
        left_ok: impl Fn(&TrackedEddy) -> bool,
        right_ok: impl Fn(&TrackedEddy) -> bool,
        min_strength: f64,
        partner: Option<u64>,
    ) -> Option<(u64, u64)> {
        let axis = self.params.x_axis;
        let unnamed = |t: &&TrackedEddy| {
            (Some(t.id) == partner || !self.names.contains_key(&t.id))
                && self.age.get(&t.id).copied().unwrap_or(0) >= self.params.min_frames
        };
        let mut best: Option<(f64, f64, u64, u64)> = None; // (strength, mismatch, l, r)
        for l in frame
            .iter()
            .filter(unnamed)
            .filter(|t| t.eddy.centre.x < axis && left_ok(t))
        {
            let mirror = DVec2::new(2.0 * axis - l.eddy.centre.x, l.eddy.centre.y);
            for r in frame
                .iter()
                .filter(unnamed)
                .filter(|t| t.eddy.centre.x > axis && right_ok(t))
            {
                let mismatch = mirror.distance(r.eddy.centre);
                if r.eddy.rotation == l.eddy.rotation || mismatch > self.params.pair_tolerance {
                    continue;
                }
                let strength = l.eddy.circulation.abs().min(r.eddy.circulation.abs());
                if strength < min_strength {
                    continue;
                }
                let better = match best {
                    None => true,
                    Some((s, m, _, _)) => strength > s || (strength == s && mismatch < m),
                };
                if better {
                    best = Some((strength, mismatch, l.id, r.id));
                }
            }
        }
        best.map(|(_, _, l, r)| (l, r))
    }
}

/// Writes every tracked eddy of every frame to a CSV file (usually `eddies.csv`), one row
/// per eddy and frame, with the header
/// `time_s,id,name,x_m,y_m,rotation,circulation_m2_s,radius_m` (name empty when unnamed,
/// rotation "ccw" or "cw").
pub fn write_eddies_csv(path: impl AsRef<Path>, tracker: &EddyTracker) -> anyhow::Result<()> {
    let path = path.as_ref();
    let file = std::fs::File::create(path)
        .with_context(|| format!("cannot create eddy table {}", path.display()))?;
    let mut out = std::io::BufWriter::new(file);
    let write = |out: &mut std::io::BufWriter<std::fs::File>| -> std::io::Result<()> {
        writeln!(
            out,
            "time_s,id,name,x_m,y_m,rotation,circulation_m2_s,radius_m"
        )?;
        for (k, frame) in tracker.frames().iter().enumerate() {
            for t in &frame.eddies {
                let e = &t.eddy;
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{}",
                    frame.time,
                    t.id,
                    tracker.name_in(t.id, k).unwrap_or(""),
                    e.centre.x,
                    e.centre.y,
                    e.rotation.as_str(),
                    e.circulation,
                    e.radius
                )?;
            }
        }
        out.flush()
    };
    write(&mut out).with_context(|| format!("cannot write eddy table {}", path.display()))
}
