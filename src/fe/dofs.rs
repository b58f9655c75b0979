//! Degrees of freedom: six components per grid in its displacement frame (CD), one per scalar
//! point; single-point constraints (SPC, SPC1, SPCADD, GRID PS), rigid elements (RBE2, RBAR)
//! and interpolation elements (RBE3) eliminated, leaving the reduced (free) unknowns the
//! solvers see.
//!
//! A constrained component is either fixed (zero) or dependent: a linear combination of free
//! unknowns. Free unknowns are numbered point by point, so a point's free components are
//! contiguous — the sparse pattern is built per point pair (see `assembly`).

use super::beam::rigid_link;
use super::rbe3::{interpolation, Observation};
use crate::model::element::Rbe3Weight;
use crate::model::{Components, ElementKind, Model, SpcCard};
use nalgebra::{Matrix3, Matrix6};
use std::collections::{BTreeSet, HashMap};

/// Why an assembly or a constraint set is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssemblyError {
    #[error("SPC set {0} selected but not defined")]
    MissingSpcSet(u32),
    #[error("{card} {id}: {message}")]
    Element {
        card: &'static str,
        id: u32,
        message: String,
    },
    #[error("grid {node} component {component} is constrained twice: {first} and {second}")]
    DoubleConstraint {
        node: u32,
        component: u8,
        first: String,
        second: String,
    },
    #[error("rigid elements form a loop through grid {node}")]
    RigidLoop { node: u32 },
    #[error("the model has no free degrees of freedom")]
    NoFreedoms,
    #[error(
        "{card} {id} is not supported ({count} {card} in the deck), and solving without it would \
         change the stiffness, the mass or the constraints"
    )]
    UnsupportedCard {
        card: String,
        id: String,
        count: usize,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum DofState {
    Free(usize),
    Fixed,
    Dependent,
}

/// How the SPC set was chosen, and what the constraints removed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConstraintReport {
    pub spc_set: Option<u32>,
    pub spc_components: usize,
    pub dependent_components: usize,
    /// Components with no stiffness that were fixed automatically (AUTOSPC), by grid id.
    pub auto_spc: Vec<(u32, u8)>,
    pub warnings: Vec<String>,
}

/// The map between model components and reduced unknowns.
#[derive(Debug, Clone)]
pub struct DofMap {
    /// Grid ids (model order) then scalar point ids.
    pub points: Vec<u32>,
    pub n_grids: usize,
    point_index: HashMap<u32, usize>,
    /// Displacement axes (columns, basic frame) of grids whose CD is not basic.
    axes: Vec<Option<Matrix3<f64>>>,
    state: Vec<DofState>,
    /// First free unknown of each point; `first_free[p+1] - first_free[p]` unknowns.
    first_free: Vec<usize>,
    /// Point owning each free unknown, and its component slot (0..6).
    owner: Vec<(u32, u8)>,
    /// Dependent component (full index 6·point + slot) as free unknowns with coefficients.
    relations: HashMap<usize, Vec<(usize, f64)>>,
    pub report: ConstraintReport,
}

/// A component's origin: which rigid element or SPC constrained it (for messages).
type Claim = HashMap<usize, String>;

impl DofMap {
    /// Numbers the unknowns of `model` with SPC set `spc_set` (and GRID PS) fixed and the
    /// dependent components of RBE2, RBAR and RBE3 eliminated.
    pub fn build(model: &Model, spc_set: Option<u32>) -> Result<DofMap, AssemblyError> {
        let n_grids = model.nodes.len();
        let mut points: Vec<u32> = model.nodes.iter().map(|n| n.id).collect();
        points.extend(model.scalar_points.iter().copied());
        let point_index: HashMap<u32, usize> =
            points.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let axes: Vec<Option<Matrix3<f64>>> = model
            .nodes
            .iter()
            .map(|n| (n.cd != 0).then(|| model.displacement_axes(n.id).expect("resolved CD")))
            .collect();
        let n_full = 6 * points.len();
        let mut state = vec![DofState::Free(0); n_full];
        // Scalar points have one component (slot 0); the other slots do not exist.
        for p in n_grids..points.len() {
            for s in 1..6 {
                state[6 * p + s] = DofState::Fixed;
            }
        }
        let mut report = ConstraintReport::default();
        let mut claims = Claim::new();

        for (i, n) in model.nodes.iter().enumerate() {
            for c in n.ps.iter() {
                state[6 * i + c as usize - 1] = DofState::Fixed;
                claims.insert(6 * i + c as usize - 1, format!("GRID {} PS", n.id));
            }
        }
        if let Some(sid) = spc_set {
            for (node, comps) in spc_entries(model, sid)? {
                let p = point_index[&node];
                let slots: Vec<usize> = if p >= n_grids {
                    vec![0]
                } else {
                    comps.iter().map(|c| c as usize - 1).collect()
                };
                for s in slots {
                    state[6 * p + s] = DofState::Fixed;
                    claims
                        .entry(6 * p + s)
                        .or_insert_with(|| format!("SPC set {sid}"));
                    report.spc_components += 1;
                }
            }
        }
        report.spc_set = spc_set;

        // Rigid elements: dependent component → (independent full component, coefficient).
        let mut raw: HashMap<usize, Vec<(usize, f64)>> = HashMap::new();
        let mut rbe3_warnings = Vec::new();
        let mut depend = |full: usize, node: u32, component: u8, what: String, terms| {
            if let Some(first) = claims.get(&full) {
                return Err(AssemblyError::DoubleConstraint {
                    node,
                    component,
                    first: first.clone(),
                    second: what,
                });
            }
            claims.insert(full, what);
            state[full] = DofState::Dependent;
            report.dependent_components += 1;
            raw.insert(full, terms);
            Ok(())
        };
        for e in model.rigids.iter() {
            let (gn, cm, gm): (u32, Components, Vec<u32>) = match &e.kind {
                ElementKind::Rbe2 { gn, cm, gm, .. } => (*gn, *cm, gm.clone()),
                ElementKind::Rbar {
                    ga,
                    gb,
                    cna,
                    cnb,
                    cma,
                    cmb,
                    ..
                } => {
                    if *cna == Components::ALL && cnb.is_empty() && cma.is_empty() {
                        (
                            *ga,
                            if cmb.is_empty() {
                                Components::ALL
                            } else {
                                *cmb
                            },
                            vec![*gb],
                        )
                    } else if *cnb == Components::ALL && cna.is_empty() && cmb.is_empty() {
                        (
                            *gb,
                            if cma.is_empty() {
                                Components::ALL
                            } else {
                                *cma
                            },
                            vec![*ga],
                        )
                    } else {
                        return Err(AssemblyError::Element {
                            card: "RBAR",
                            id: e.id,
                            message: "only RBARs with all six independent components at one end are supported".into(),
                        });
                    }
                }
                ElementKind::Rbe3 {
                    refgrid,
                    refc,
                    weights,
                    um,
                    ..
                } => {
                    let what = format!("RBE3 {}", e.id);
                    let rbe3 = Rbe3 {
                        id: e.id,
                        refgrid: *refgrid,
                        refc: *refc,
                        weights,
                        um,
                    };
                    let rows =
                        rbe3_relations(model, &point_index, &axes, &rbe3, &mut rbe3_warnings)?;
                    let n = point_index[refgrid];
                    for (c, terms) in refc.iter().zip(rows) {
                        depend(6 * n + c as usize - 1, *refgrid, c, what.clone(), terms)?;
                    }
                    continue;
                }
                _ => unreachable!("model.rigids holds rigid elements only"),
            };
            let n = point_index[&gn];
            let xn = model.nodes.as_slice()[n].position;
            let tn = six(axes_of(&axes, n));
            for &d in &gm {
                let dp = point_index[&d];
                if dp == n {
                    return Err(AssemblyError::Element {
                        card: e.card_name(),
                        id: e.id,
                        message: format!("grid {d} is both independent and dependent"),
                    });
                }
                let r = model.nodes.as_slice()[dp].position - xn;
                // q_d = T_dᵀ W(r) T_n q_n, row by row for the dependent components.
                let relation = six(axes_of(&axes, dp)).transpose() * rigid_link(&r) * tn;
                for c in cm.iter() {
                    let row = relation.row(c as usize - 1);
                    let terms = (0..6)
                        .filter(|&k| row[k].abs() > 0.0)
                        .map(|k| (6 * n + k, row[k]))
                        .collect();
                    let what = format!("{} {}", e.card_name(), e.id);
                    depend(6 * dp + c as usize - 1, d, c, what, terms)?;
                }
            }
        }
        report.warnings.extend(rbe3_warnings);

        let mut map = DofMap {
            points,
            n_grids,
            point_index,
            axes,
            state,
            first_free: Vec::new(),
            owner: Vec::new(),
            relations: HashMap::new(),
            report,
        };
        map.number();
        // Resolve chains of rigid elements down to free unknowns.
        let mut resolved = HashMap::with_capacity(raw.len());
        for &full in raw.keys() {
            let mut out = Vec::new();
            map.resolve(full, 1.0, &raw, &mut out, 0)?;
            resolved.insert(full, compact(out));
        }
        map.relations = resolved;
        if map.owner.is_empty() {
            return Err(AssemblyError::NoFreedoms);
        }
        Ok(map)
    }

    /// Numbers the free components point by point.
    fn number(&mut self) {
        self.first_free.clear();
        self.owner.clear();
        for p in 0..self.points.len() {
            self.first_free.push(self.owner.len());
            for s in 0..6 {
                if let DofState::Free(_) = self.state[6 * p + s] {
                    self.state[6 * p + s] = DofState::Free(self.owner.len());
                    self.owner.push((p as u32, s as u8));
                }
            }
        }
        self.first_free.push(self.owner.len());
    }

    fn resolve(
        &self,
        full: usize,
        coef: f64,
        raw: &HashMap<usize, Vec<(usize, f64)>>,
        out: &mut Vec<(usize, f64)>,
        depth: usize,
    ) -> Result<(), AssemblyError> {
        if depth > 64 {
            return Err(AssemblyError::RigidLoop {
                node: self.points[full / 6],
            });
        }
        match self.state[full] {
            DofState::Free(r) => out.push((r, coef)),
            DofState::Fixed => {}
            DofState::Dependent => {
                for &(f, a) in &raw[&full] {
                    self.resolve(f, coef * a, raw, out, depth + 1)?;
                }
            }
        }
        Ok(())
    }

    /// Number of free unknowns.
    pub fn len(&self) -> usize {
        self.owner.len()
    }

    pub fn is_empty(&self) -> bool {
        self.owner.is_empty()
    }

    pub fn point_of(&self, id: u32) -> Option<usize> {
        self.point_index.get(&id).copied()
    }

    /// Free unknowns of point `p`: `first..last`.
    pub fn free_range(&self, p: usize) -> std::ops::Range<usize> {
        self.first_free[p]..self.first_free[p + 1]
    }

    /// (point id, component 1..6, or 0 for a scalar point) of free unknown `r`.
    pub fn describe(&self, r: usize) -> (u32, u8) {
        let (p, s) = self.owner[r];
        let p = p as usize;
        (self.points[p], if p >= self.n_grids { 0 } else { s + 1 })
    }

    /// Point owning free unknown `r`.
    pub fn owner_point(&self, r: usize) -> usize {
        self.owner[r].0 as usize
    }

    /// Component slot (0..6) of free unknown `r` in its point's CD frame.
    pub fn slot(&self, r: usize) -> usize {
        self.owner[r].1 as usize
    }

    /// Whether grid point `p` has a displacement frame (CD) other than the basic one.
    pub fn has_cd_frame(&self, p: usize) -> bool {
        axes_of(&self.axes, p).is_some()
    }

    /// Adds `coef ·` (component `slot` of point `p` in its CD frame) to `out` as free unknowns.
    pub fn expand_cd(&self, p: usize, slot: usize, coef: f64, out: &mut Vec<(usize, f64)>) {
        let full = 6 * p + slot;
        match self.state[full] {
            DofState::Free(r) => out.push((r, coef)),
            DofState::Fixed => {}
            DofState::Dependent => {
                out.extend(self.relations[&full].iter().map(|&(r, a)| (r, a * coef)))
            }
        }
    }

    /// Adds basic-frame component `k` (0..6) of grid `p` to `out` as free unknowns.
    pub fn expand_basic(&self, p: usize, k: usize, out: &mut Vec<(usize, f64)>) {
        match axes_of(&self.axes, p) {
            None => self.expand_cd(p, k, 1.0, out),
            Some(t) => {
                let (base, row) = (k / 3 * 3, k % 3);
                for c in 0..3 {
                    let a = t[(row, c)];
                    if a != 0.0 {
                        self.expand_cd(p, base + c, a, out);
                    }
                }
            }
        }
    }

    /// Displacement of grid point `p` (basic frame: ux uy uz rx ry rz) from reduced values.
    pub fn grid_displacement(&self, p: usize, x: &[f64]) -> [f64; 6] {
        let mut tmp = Vec::new();
        std::array::from_fn(|k| {
            tmp.clear();
            self.expand_basic(p, k, &mut tmp);
            tmp.iter().map(|&(r, a)| a * x[r]).sum()
        })
    }

    /// Displacements of every grid (basic frame) from reduced values.
    pub fn grid_displacements(&self, x: &[f64]) -> Vec<[f64; 6]> {
        (0..self.n_grids)
            .map(|p| self.grid_displacement(p, x))
            .collect()
    }

    /// Fixes more free unknowns (AUTOSPC) and renumbers. Returns old → new index.
    pub fn fix(&mut self, removed: &[usize]) -> Vec<Option<usize>> {
        for &r in removed {
            let (p, s) = self.owner[r];
            self.state[6 * p as usize + s as usize] = DofState::Fixed;
            let (id, c) = self.describe(r);
            self.report.auto_spc.push((id, c));
        }
        // several rounds (untouched, then singular components) still report in model order
        let index = &self.point_index;
        self.report
            .auto_spc
            .sort_by_cached_key(|&(id, c)| (index[&id], c));
        let old_owner = std::mem::take(&mut self.owner);
        self.number();
        let remap: Vec<Option<usize>> = old_owner
            .iter()
            .map(|&(p, s)| match self.state[6 * p as usize + s as usize] {
                DofState::Free(r) => Some(r),
                _ => None,
            })
            .collect();
        for terms in self.relations.values_mut() {
            *terms = terms
                .iter()
                .filter_map(|&(r, a)| remap[r].map(|n| (n, a)))
                .collect();
        }
        remap
    }
}

/// An RBE3 fit conditioned worse than this gets a warning: the reference's motion is then
/// hundreds of times its grids' (nearly collinear grids).
const ILL_CONDITIONED_FIT: f64 = 1e-6;

/// The fields of an RBE3 card that its relations need.
struct Rbe3<'a> {
    id: u32,
    refgrid: u32,
    refc: Components,
    weights: &'a [Rbe3Weight],
    um: &'a [(u32, Components)],
}

/// The REFC components of an RBE3's reference grid, in REFC order, each as independent full
/// components with coefficients (see [`super::rbe3`]); an ill-conditioned fit adds a warning.
fn rbe3_relations(
    model: &Model,
    point_index: &HashMap<u32, usize>,
    axes: &[Option<Matrix3<f64>>],
    rbe3: &Rbe3<'_>,
    warnings: &mut Vec<String>,
) -> Result<Vec<Vec<(usize, f64)>>, AssemblyError> {
    let &Rbe3 {
        id,
        refgrid,
        refc,
        weights,
        um,
    } = rbe3;
    let refuse = |message: String| AssemblyError::Element {
        card: "RBE3",
        id,
        message,
    };
    if !um.is_empty() {
        return Err(refuse(
            "UM (dependent components moved to independent grids) is not supported".into(),
        ));
    }
    let n_grids = model.nodes.len();
    let grid = |g: u32| match point_index.get(&g) {
        Some(&p) if p < n_grids => Ok(p),
        Some(_) => Err(refuse(format!("grid {g} is a scalar point"))),
        None => Err(refuse(format!("grid {g} does not exist"))),
    };
    let reference = grid(refgrid)?;
    let position = |p: usize| model.nodes.as_slice()[p].position;
    let mut members = Vec::new();
    for group in weights {
        if !(group.weight.is_finite() && group.weight > 0.0) {
            return Err(refuse(format!("weight {} must be positive", group.weight)));
        }
        if group.components.iter().any(|c| c > 3) {
            return Err(refuse(format!(
                "independent components {}: only translations (1, 2, 3) are supported",
                group.components.digits()
            )));
        }
        for &g in &group.nodes {
            let p = grid(g)?;
            if p == reference {
                return Err(refuse(format!(
                    "grid {g} is both the reference and an independent grid"
                )));
            }
            members.push((p, group));
        }
    }
    // the fit is taken about the weighted centroid of the independent grids (translations and
    // rotations decouple there, however far the reference is) and carried to the reference
    let total: f64 = members.iter().map(|(_, g)| g.weight).sum();
    let centroid = members
        .iter()
        .map(|&(p, g)| position(p) * g.weight)
        .sum::<nalgebra::Vector3<f64>>()
        / total;
    let spread = (members
        .iter()
        .map(|&(p, g)| g.weight * (position(p) - centroid).norm_squared())
        .sum::<f64>()
        / total)
        .sqrt();
    let mut observed = Vec::new();
    let mut observations = Vec::new();
    for &(p, group) in &members {
        // CD components of grid p under a rigid motion about the centroid (basic frame)
        let seen = six(axes_of(axes, p)).transpose() * rigid_link(&(position(p) - centroid));
        for c in group.components.iter() {
            observed.push(6 * p + c as usize - 1);
            observations.push(Observation {
                weight: group.weight,
                h: seen.row(c as usize - 1).transpose(),
            });
        }
    }
    let transfer =
        six(axes_of(axes, reference)).transpose() * rigid_link(&(position(reference) - centroid));
    let slots: Vec<usize> = refc.iter().map(|c| c as usize - 1).collect();
    let length = if spread > 0.0 { spread } else { 1.0 };
    let fit = interpolation(&observations, &transfer, &slots, length).map_err(|slot| {
        refuse(format!(
            "its independent components cannot determine reference component {} (grids on one \
             line, or too few components): give three grids not on one line, or leave the \
             component out of REFC",
            slot + 1
        ))
    })?;
    if fit.conditioning < ILL_CONDITIONED_FIT {
        warnings.push(format!(
            "RBE3 {id}: its independent grids barely fix the reference (fit conditioning \
             {:.1e}, nearly on one line?): the reference amplifies their motion",
            fit.conditioning
        ));
    }
    let rows = fit.rows;
    Ok(rows
        .into_iter()
        .map(|row| {
            observed
                .iter()
                .zip(row)
                .filter(|&(_, a)| a != 0.0)
                .map(|(&full, a)| (full, a))
                .collect()
        })
        .collect())
}

fn axes_of(axes: &[Option<Matrix3<f64>>], p: usize) -> Option<Matrix3<f64>> {
    axes.get(p).copied().flatten()
}

/// Block-diagonal 6×6 rotation from a 3×3 one (identity for the basic frame).
fn six(t: Option<Matrix3<f64>>) -> Matrix6<f64> {
    let mut m = Matrix6::identity();
    if let Some(t) = t {
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&t);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&t);
    }
    m
}

/// Sums repeated unknowns and drops exact zeros.
fn compact(mut terms: Vec<(usize, f64)>) -> Vec<(usize, f64)> {
    terms.sort_by_key(|t| t.0);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(terms.len());
    for (r, a) in terms {
        match out.last_mut() {
            Some(last) if last.0 == r => last.1 += a,
            _ => out.push((r, a)),
        }
    }
    out.retain(|t| t.1 != 0.0);
    out
}

/// (point id, components) of SPC set `sid`, SPCADD expanded.
fn spc_entries(model: &Model, sid: u32) -> Result<Vec<(u32, Components)>, AssemblyError> {
    let mut sets = BTreeSet::new();
    let mut todo = vec![sid];
    while let Some(s) = todo.pop() {
        if !sets.insert(s) {
            continue;
        }
        let mut found = false;
        for card in model.spcs.iter().filter(|c| c.sid() == s) {
            found = true;
            if let SpcCard::Add { sets: more, .. } = card {
                todo.extend(more);
            }
        }
        if !found {
            return Err(AssemblyError::MissingSpcSet(s));
        }
    }
    let mut out = Vec::new();
    for card in model.spcs.iter().filter(|c| sets.contains(&c.sid())) {
        match card {
            SpcCard::Spc {
                node, components, ..
            } => out.push((*node, *components)),
            SpcCard::Spc1 {
                components, nodes, ..
            } => out.extend(nodes.iter().map(|&n| (n, *components))),
            SpcCard::Add { .. } => {}
        }
    }
    Ok(out)
}

/// The SPC set a modal run uses: the case control's `SPC = n`, else the only set defined
/// (with a warning), else none.
pub fn selected_spc_set(model: &Model, warnings: &mut Vec<String>) -> Option<u32> {
    if let Some(s) = model.spc_selection() {
        return Some(s);
    }
    let ids = model.spc_set_ids();
    // SPCADD members are not selections of their own: take the sets nobody adds.
    let added: BTreeSet<u32> = model
        .spcs
        .iter()
        .filter_map(|c| match c {
            SpcCard::Add { sets, .. } => Some(sets.clone()),
            _ => None,
        })
        .flatten()
        .collect();
    let top: Vec<u32> = ids.difference(&added).copied().collect();
    match top.as_slice() {
        [only] => {
            warnings.push(format!(
                "no SPC selected in the case control: using the only SPC set, {only}"
            ));
            Some(*only)
        }
        [] => None,
        many => {
            warnings.push(format!(
                "no SPC selected in the case control and several sets exist ({many:?}): none used"
            ));
            None
        }
    }
}
