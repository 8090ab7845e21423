//! A block of lattice cells: populations (structure of arrays, padded, shifted,
//! in-place AA streaming), cell flags and the uniform body force. Today one block
//! is the whole periodic domain; the seam for domain decomposition and accelerators
//! is described in docs/lbm.md.

use crate::drivers::divergence::DivergenceCheck;
use crate::kernel::collision::gradient_les::LesField;
use crate::kernel::collision::GradientClosure;
use crate::kernel::collision::{density_momentum, Collision};
use crate::kernel::flags::{BoundaryHook, CellFlag, NoHook};
use crate::kernel::lattice::{opposite, Lattice};
use crate::kernel::storage::Storage;
use crate::kernel::stream_aa::{self, Layout, SyncPtr};
use crate::LbmError;
use std::marker::PhantomData;

/// Elements from the start of one direction's array to the next (N rounded up to a
/// vector, then padded): a multiple of 8, and 27 cache lines past a multiple of 4 KB,
/// one way of the L1. The kernel walks the Q arrays at the same x, each a few lines
/// ahead by prefetch; 27 lines apart (mod 64 sets) the 19 streams sit 3–4 sets apart
/// and their windows barely share a set. The former fixed pad of 16 floats put them
/// on consecutive sets whenever N was a multiple of 1024, five streams deep per set
/// (measured: docs/performance.md, "Spreading the streams over the L1 sets").
fn direction_stride(n: usize, element_bytes: usize) -> usize {
    const WAY_BYTES: usize = 4096;
    const SPREAD_BYTES: usize = 27 * 64;
    let (way, spread) = (WAY_BYTES / element_bytes, SPREAD_BYTES / element_bytes);
    let base = n.div_ceil(8) * 8;
    base + (spread + way - base % way) % way
}

/// Density and velocity of every cell, x fastest (index x + nx·(y + ny·z)).
#[derive(Clone, Debug, PartialEq)]
pub struct MacroFields {
    /// ρ in lattice units (1 at rest); 1 in non-fluid cells.
    pub rho: Vec<f32>,
    /// u in lattice units (cells per step), including the Guo half-force shift;
    /// zero in non-fluid cells.
    pub u: Vec<[f32; 3]>,
}

/// The lattice Boltzmann state of one block of `nx × ny × nz` cells, periodic in
/// every direction (links into non-fluid cells bounce back).
pub struct Grid<L: Lattice, S: Storage = f32> {
    nx: usize,
    ny: usize,
    nz: usize,
    stride: usize,
    f: Vec<S>,
    flags: Vec<CellFlag>,
    /// Per row r = y + ny·z: its fast spans (see stream_aa.rs), valid for the flags
    /// except in rows listed in `dirty_rows` and their neighbours.
    spans: Vec<Vec<[u32; 2]>>,
    /// Rows whose flags changed since the spans were last computed (each once).
    dirty_rows: Vec<u32>,
    dirty_mark: Vec<bool>,
    /// Whether rows with any non-plain cell are split into spans; off, such rows run
    /// whole on the scalar path (the earlier kernel, kept to check the split).
    split_rows: bool,
    force: Option<[f32; 3]>,
    steps: u64,
    /// Velocity and eddy viscosity of a gradient-based LES closure, made by the
    /// first step with one ([`Collision::gradient_closure`]).
    les: Option<LesField>,
    _lattice: PhantomData<L>,
}

impl<L: Lattice, S: Storage> Grid<L, S> {
    /// An all-fluid grid at rest (ρ = 1, u = 0). Errors if a dimension is zero or the
    /// storage size overflows.
    pub fn new(dims: [usize; 3]) -> Result<Self, LbmError> {
        let [nx, ny, nz] = dims;
        let bad = |reason| LbmError::InvalidGrid { nx, ny, nz, reason };
        if nx == 0 || ny == 0 || nz == 0 {
            return Err(bad("every dimension needs at least one cell"));
        }
        let n = nx
            .checked_mul(ny)
            .and_then(|v| v.checked_mul(nz))
            .ok_or(bad("cell count overflows; use fewer cells"))?;
        let stride = direction_stride(n, S::BYTES);
        let len = stride
            .checked_mul(L::Q)
            .ok_or(bad("population storage overflows; use fewer cells"))?;
        Ok(Grid {
            nx,
            ny,
            nz,
            stride,
            f: crate::kernel::memory::filled_vec(len, S::encode(0.0)),
            flags: vec![CellFlag::FLUID; n],
            spans: vec![vec![[0, nx as u32]]; ny * nz],
            dirty_rows: Vec::new(),
            dirty_mark: vec![false; ny * nz],
            split_rows: true,
            force: None,
            steps: 0,
            les: None,
            _lattice: PhantomData,
        })
    }

    /// Cells along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        [self.nx, self.ny, self.nz]
    }

    /// Number of cells (fluid or not).
    pub fn cells(&self) -> usize {
        self.nx * self.ny * self.nz
    }

    /// Updates performed so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Bytes held by populations and flags (the padding included).
    pub fn memory_bytes(&self) -> usize {
        self.f.len() * std::mem::size_of::<S>() + self.flags.len()
    }

    /// Bytes moved per cell update by the bulk kernel: Q populations read and written.
    pub fn bytes_per_update() -> usize {
        2 * L::Q * S::BYTES
    }

    /// Linear index of (x, y, z), x fastest.
    pub fn index(&self, cell: [usize; 3]) -> Result<usize, LbmError> {
        let [x, y, z] = cell;
        if x >= self.nx || y >= self.ny || z >= self.nz {
            return Err(LbmError::OutOfRange {
                x,
                y,
                z,
                nx: self.nx,
                ny: self.ny,
                nz: self.nz,
            });
        }
        Ok(x + self.nx * (y + self.ny * z))
    }

    /// Flag of a cell.
    pub fn flag(&self, cell: [usize; 3]) -> Result<CellFlag, LbmError> {
        Ok(self.flags[self.index(cell)?])
    }

    /// All flags, x fastest.
    pub fn flags(&self) -> &[CellFlag] {
        &self.flags
    }

    /// Sets the flag of a cell. A cell turned fluid keeps whatever populations its
    /// slots hold; initialise it (e.g. `set_equilibrium`) before stepping.
    pub fn set_flag(&mut self, cell: [usize; 3], flag: CellFlag) -> Result<(), LbmError> {
        let i = self.index(cell)?;
        if self.flags[i] != flag {
            self.flags[i] = flag;
            let r = i / self.nx;
            if !self.dirty_mark[r] {
                self.dirty_mark[r] = true;
                self.dirty_rows.push(r as u32);
            }
        }
        Ok(())
    }

    /// Whether rows with a few non-plain cells run their plain spans on the vector
    /// path (default) or run whole on the scalar path; results are bit-identical
    /// either way, which is what turning it off is for (validation, timing).
    pub fn set_split_rows(&mut self, on: bool) {
        if self.split_rows != on {
            self.split_rows = on;
            self.recompute_all_spans();
        }
    }

    /// Recomputes the spans of every row (after the flags changed wholesale).
    fn recompute_all_spans(&mut self) {
        self.dirty_rows.clear();
        self.dirty_mark.fill(false);
        let mut all: Vec<usize> = (0..self.ny * self.nz).collect();
        self.recompute_spans(&mut all);
    }

    /// Cells on the vector path / all fluid cells, for the current flags.
    pub fn fast_cells(&mut self) -> (usize, usize) {
        self.refresh_rows();
        let fast = self
            .spans
            .iter()
            .flatten()
            .map(|s| (s[1] - s[0]) as usize)
            .sum();
        (fast, self.flags.iter().filter(|f| f.is_fluid()).count())
    }

    /// Uniform body force density (lattice units: momentum per cell per step) applied
    /// with Guo's scheme, or `None`.
    pub fn set_body_force(&mut self, force: Option<[f32; 3]>) -> Result<(), LbmError> {
        if let Some(fb) = force {
            for v in fb {
                if !v.is_finite() || v.abs() > 0.1 {
                    return Err(LbmError::InvalidParameter {
                        name: "body force (lattice units)",
                        value: v as f64,
                        fix: "use a finite force density below 0.1 per cell per step",
                    });
                }
            }
        }
        self.force = force;
        Ok(())
    }

    /// The body force density in lattice units, if any.
    pub fn body_force(&self) -> Option<[f32; 3]> {
        self.force
    }

    /// Storage element index of population `i` of cell (x, y, z) in the current
    /// parity (see stream_aa.rs).
    fn slot(&self, x: usize, y: usize, z: usize, i: usize) -> usize {
        let cell = x + self.nx * (y + self.ny * z);
        if self.steps % 2 == 0 {
            return i * self.stride + cell;
        }
        let src = self.layout().neighbour(x, y, z, L::C[i], -1);
        if self.flags[src].is_fluid() {
            opposite(i) * self.stride + src
        } else {
            i * self.stride + cell
        }
    }

    fn layout(&self) -> Layout<'_> {
        Layout {
            nx: self.nx,
            ny: self.ny,
            nz: self.nz,
            stride: self.stride,
            flags: &self.flags,
            spans: &self.spans,
            les: None,
        }
    }

    /// Shifted populations g_i = f_i − w_i of a cell (lattice units).
    pub fn shifted_populations(&self, cell: [usize; 3]) -> Result<L::Pops<f32>, LbmError> {
        self.index(cell)?;
        let [x, y, z] = cell;
        let mut g = L::splat(0.0f32);
        for i in 0..L::Q {
            g[i] = self.f[self.slot(x, y, z, i)].decode();
        }
        Ok(g)
    }

    /// Shifted population g_i = f_i − w_i of the cell with linear index `cell`
    /// (x fastest), as the next update will read it; for the boundary code, which
    /// gathers a few values per link between steps. Errors when out of range.
    pub fn shifted_population_at(&self, cell: usize, i: usize) -> Result<f32, LbmError> {
        let (x, y, z) = self.coords_checked(cell, i)?;
        Ok(self.f[self.slot(x, y, z, i)].decode())
    }

    /// Overwrites the shifted population g_i of the cell with linear index `cell`
    /// (between steps; used by sponge layers). Errors when out of range.
    pub fn set_shifted_population_at(
        &mut self,
        cell: usize,
        i: usize,
        g: f32,
    ) -> Result<(), LbmError> {
        let (x, y, z) = self.coords_checked(cell, i)?;
        let s = self.slot(x, y, z, i);
        self.f[s] = S::encode(g);
        Ok(())
    }

    /// Rewrites the shifted populations of the listed cells between steps, in
    /// parallel: `f(item, g)` gets the Q populations of `cell(item)` (lattice.rs order)
    /// and changes them in place. Cells must be strictly increasing and in range:
    /// every (cell, direction) owns one slot in either AA parity, so distinct cells
    /// write disjoint slots and the result is the same for any thread count.
    pub fn par_rewrite_cells<T, C, F>(&mut self, items: &[T], cell: C, f: F) -> Result<(), LbmError>
    where
        T: Sync,
        C: Fn(&T) -> usize + Sync,
        F: Fn(&T, &mut [f32]) + Sync,
    {
        use rayon::prelude::*;
        let n = self.cells();
        let mut last = None;
        for it in items {
            let c = cell(it);
            if c >= n || last.is_some_and(|l| c <= l) {
                return Err(LbmError::InvalidParameter {
                    name: "par_rewrite_cells cell list",
                    value: c as f64,
                    fix: "list distinct in-range cells in increasing order",
                });
            }
            last = Some(c);
        }
        let ptr = SyncPtr(self.f.as_mut_ptr());
        let this = &*self;
        items.par_chunks(1024).for_each(|chunk| {
            let mut g = L::splat(0.0f32);
            let mut slots = L::splat(0usize);
            for it in chunk {
                let (x, y, z) = this.xyz(cell(it));
                for i in 0..L::Q {
                    slots[i] = this.slot(x, y, z, i);
                    // SAFETY: slot() is in bounds of `f`; no other chunk touches this
                    // cell's slots (distinct cells, checked above), and `this` only
                    // reads the flags, never `f`.
                    g[i] = unsafe { (*ptr.get().add(slots[i])).decode() };
                }
                f(it, g.as_mut());
                for i in 0..L::Q {
                    // SAFETY: as above.
                    unsafe { *ptr.get().add(slots[i]) = S::encode(g[i]) };
                }
            }
        });
        Ok(())
    }

    fn coords_checked(&self, cell: usize, i: usize) -> Result<(usize, usize, usize), LbmError> {
        if cell >= self.cells() {
            return Err(LbmError::OutOfRange {
                x: cell,
                y: 0,
                z: 0,
                nx: self.nx,
                ny: self.ny,
                nz: self.nz,
            });
        }
        if i >= L::Q {
            return Err(LbmError::WrongLength {
                what: "population direction index",
                got: i,
                want: L::Q,
            });
        }
        Ok(self.xyz(cell))
    }

    /// (x, y, z) of the linear index `cell` (x fastest); unchecked.
    #[inline]
    fn xyz(&self, cell: usize) -> (usize, usize, usize) {
        let r = cell / self.nx;
        (cell % self.nx, r % self.ny, r / self.ny)
    }

    /// Shifted post-collision population g*_i = f*_i − w_i of the cell with linear
    /// index `cell`, valid between an even and an odd update (odd `steps`): then every
    /// fluid cell keeps its own post-collision values locally (slot (x, ī), see
    /// stream_aa.rs), whatever the flags of its neighbours, which is what lets a
    /// moving body change flags at that instant. Errors at even parity.
    pub fn post_collision_at(&self, cell: usize, i: usize) -> Result<f32, LbmError> {
        self.coords_checked(cell, i)?;
        self.check_odd()?;
        Ok(self.f[opposite(i) * self.stride + cell].decode())
    }

    /// Overwrites the shifted post-collision population g*_i of a cell (odd `steps`
    /// only, see [`Grid::post_collision_at`]); the next (odd) update streams it out.
    pub fn set_post_collision_at(&mut self, cell: usize, i: usize, g: f32) -> Result<(), LbmError> {
        self.coords_checked(cell, i)?;
        self.check_odd()?;
        self.f[opposite(i) * self.stride + cell] = S::encode(g);
        Ok(())
    }

    fn check_odd(&self) -> Result<(), LbmError> {
        if self.steps % 2 == 0 {
            return Err(LbmError::InvalidParameter {
                name: "grid step parity for post-collision access",
                value: self.steps as f64,
                fix: "read or write post-collision populations only after an odd number of \
                      updates (between the even and the odd half of an AA pair)",
            });
        }
        Ok(())
    }

    /// Populations f_i of a cell (lattice units), in the lattice.rs order.
    pub fn populations(&self, cell: [usize; 3]) -> Result<L::Pops<f32>, LbmError> {
        let mut g = self.shifted_populations(cell)?;
        for i in 0..L::Q {
            g[i] += L::w32(i);
        }
        Ok(g)
    }

    /// Sets the populations f_i of a cell (unshifted, lattice units).
    pub fn set_populations(&mut self, cell: [usize; 3], f: &[f32]) -> Result<(), LbmError> {
        self.index(cell)?;
        if f.len() != L::Q {
            return Err(LbmError::WrongLength {
                what: "populations",
                got: f.len(),
                want: L::Q,
            });
        }
        let [x, y, z] = cell;
        for i in 0..L::Q {
            let s = self.slot(x, y, z, i);
            self.f[s] = S::encode(f[i] - L::w32(i));
        }
        Ok(())
    }

    /// Sets a cell to the second-order equilibrium of density `rho` and velocity `u`
    /// (lattice units), computed in shifted form.
    pub fn set_equilibrium(
        &mut self,
        cell: [usize; 3],
        rho: f32,
        u: [f32; 3],
    ) -> Result<(), LbmError> {
        self.index(cell)?;
        if !(rho.is_finite() && rho > 0.0) || u.iter().any(|v| !v.is_finite()) {
            return Err(LbmError::InvalidParameter {
                name: "initial density",
                value: rho as f64,
                fix: "give a positive finite density and a finite velocity",
            });
        }
        let [x, y, z] = cell;
        let usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        for i in 0..L::Q {
            let c = L::C[i];
            let cu = c[0] as f32 * u[0] + c[1] as f32 * u[1] + c[2] as f32 * u[2];
            let g = L::w32(i) * ((rho - 1.0) + rho * (3.0 * cu + 4.5 * cu * cu - 1.5 * usq));
            let s = self.slot(x, y, z, i);
            self.f[s] = S::encode(g);
        }
        Ok(())
    }

    /// Density ρ and velocity u (lattice units, Guo half-force included) of a cell.
    pub fn macroscopic(&self, cell: [usize; 3]) -> Result<(f32, [f32; 3]), LbmError> {
        let g = self.shifted_populations(cell)?;
        let (drho, j) = density_momentum::<L, f32, _>(&g);
        let rho = 1.0 + drho;
        let h = self.force.unwrap_or([0.0; 3]);
        Ok((
            rho,
            [
                (j[0] + 0.5 * h[0]) / rho,
                (j[1] + 0.5 * h[1]) / rho,
                (j[2] + 0.5 * h[2]) / rho,
            ],
        ))
    }

    /// ρ and u of every cell (see [`MacroFields`]) from the stored populations: in a
    /// cell next to a boundary whose missing populations a rule rebuilds, this is the
    /// plain bounce-back state; [`crate::FlowCase::macro_fields`] applies the rules.
    pub fn macro_fields(&self) -> MacroFields {
        let n = self.cells();
        let mut rho = vec![1.0f32; n];
        let mut u = vec![[0.0f32; 3]; n];
        for z in 0..self.nz {
            for y in 0..self.ny {
                for x in 0..self.nx {
                    let i = x + self.nx * (y + self.ny * z);
                    if self.flags[i].is_fluid() {
                        // In range by construction.
                        let (r, v) = self.macroscopic([x, y, z]).unwrap_or((1.0, [0.0; 3]));
                        rho[i] = r;
                        u[i] = v;
                    }
                }
            }
        }
        MacroFields { rho, u }
    }

    /// Total mass Σρ and raw momentum Σ Σ_i f_i c_i over fluid cells (lattice units,
    /// summed in f64; without the half-force shift, so it is what collisions conserve).
    pub fn totals(&self) -> (f64, [f64; 3]) {
        let mut m = 0.0f64;
        let mut p = [0.0f64; 3];
        for z in 0..self.nz {
            for y in 0..self.ny {
                for x in 0..self.nx {
                    if !self.flags[x + self.nx * (y + self.ny * z)].is_fluid() {
                        continue;
                    }
                    let Ok(g) = self.shifted_populations([x, y, z]) else {
                        continue;
                    };
                    for i in 0..L::Q {
                        let v = g[i] as f64;
                        m += v + L::W[i];
                        for a in 0..3 {
                            p[a] += v * L::C[i][a] as f64;
                        }
                    }
                }
            }
        }
        (m, p)
    }

    /// Recomputes the spans of the rows whose flags changed and of their neighbour
    /// rows, whose spans depend on them: a moving body costs its shell of rows, not
    /// the domain. Runs before each step; call it after painting many flags to keep
    /// that cost out of the first step.
    pub(crate) fn refresh_rows(&mut self) {
        if self.dirty_rows.is_empty() {
            return;
        }
        let (ny, nz) = (self.ny, self.nz);
        let mut rows: Vec<usize> = Vec::with_capacity(9 * self.dirty_rows.len());
        for &r in &self.dirty_rows {
            let (y, z) = (r as usize % ny, r as usize / ny);
            self.dirty_mark[r as usize] = false;
            for dz in -1..=1isize {
                for dy in -1..=1isize {
                    let yy = stream_aa::wrap(y as isize + dy, ny);
                    let zz = stream_aa::wrap(z as isize + dz, nz);
                    rows.push(yy + ny * zz);
                }
            }
        }
        self.dirty_rows.clear();
        rows.sort_unstable();
        rows.dedup();
        self.recompute_spans(&mut rows);
    }

    /// Spans of the given rows (sorted, distinct) from the flags.
    fn recompute_spans(&mut self, rows: &mut [usize]) {
        use rayon::prelude::*;
        let (nx, ny, nz) = (self.nx, self.ny, self.nz);
        let flags = &self.flags;
        let split = self.split_rows;
        let fresh: Vec<Vec<[u32; 2]>> = rows
            .par_iter()
            .map(|&r| row_spans::<L>(flags, [nx, ny, nz], r, split))
            .collect();
        for (&r, s) in rows.iter().zip(fresh) {
            self.spans[r] = s;
        }
    }

    /// One time step of every fluid cell with collision `col` and plain halfway
    /// bounce-back on links into non-fluid cells.
    pub fn step<C: Collision>(&mut self, col: &C) {
        self.step_with_hook(col, &NoHook);
    }

    /// One time step, letting `hook` rewrite the populations of fluid cells next to
    /// non-fluid ones before they collide.
    pub fn step_with_hook<C: Collision, H: BoundaryHook>(&mut self, col: &C, hook: &H) {
        self.refresh_rows();
        let closure = col.gradient_closure().filter(|_| col.variant() == 2);
        if let (Some(m), None) = (closure, &self.les) {
            self.les = Some(self.initial_les_field(&m));
        }
        let ptr = SyncPtr(self.f.as_mut_ptr());
        let even = self.steps % 2 == 0;
        let force = self.force;
        let les = closure.and(self.les.as_mut()).map(|l| l.ptrs());
        let layout = Layout {
            les,
            ..self.layout()
        };
        stream_aa::update::<L, S, C, H>(ptr, &layout, even, col, hook, force);
        self.steps += 1;
        if let (Some(m), Some(l)) = (closure, self.les.as_mut()) {
            l.update(&m, &self.flags, [self.nx, self.ny, self.nz]);
        }
    }

    /// The field of a gradient-based closure before its first step: the velocity
    /// of the populations as they stand, and its eddy viscosity. (After that the
    /// kernel stores each cell's velocity as it collides it.)
    fn initial_les_field(&self, m: &GradientClosure) -> LesField {
        let mut l = LesField::new(self.cells());
        for (c, u) in self.macro_fields().u.into_iter().enumerate() {
            l.set_u(c, u);
        }
        l.update(m, &self.flags, [self.nx, self.ny, self.nz]);
        l
    }

    /// The eddy viscosity of the last step's gradient-based closure (lattice units,
    /// per cell, x fastest; zero in non-fluid cells), or `None` before one ran.
    pub fn eddy_viscosity(&self) -> Option<&[f32]> {
        self.les.as_ref().map(|l| l.nu_t())
    }

    /// Runs `steps` updates, checking for divergence every `check.every` steps and at
    /// the end; on divergence returns the error naming the step and cell.
    pub fn run<C: Collision>(
        &mut self,
        col: &C,
        steps: u64,
        check: &DivergenceCheck,
    ) -> Result<(), LbmError> {
        check.validate()?;
        for k in 1..=steps {
            self.step(col);
            if k % check.every as u64 == 0 || k == steps {
                check.check(self)?;
            }
        }
        Ok(())
    }
}

/// Fast spans of row `r` = y + ny·z: maximal runs of fluid cells all of whose lattice
/// neighbours (periodic wrap) are fluid. Without `split`, the whole row when every
/// cell qualifies and nothing otherwise.
fn row_spans<L: Lattice>(
    flags: &[CellFlag],
    [nx, ny, nz]: [usize; 3],
    r: usize,
    split: bool,
) -> Vec<[u32; 2]> {
    let (y, z) = (r % ny, r / ny);
    let row = |yy: usize, zz: usize| &flags[(yy + ny * zz) * nx..(yy + ny * zz + 1) * nx];
    let mut ok: Vec<bool> = row(y, z).iter().map(|f| f.is_fluid()).collect();
    for c in L::C.iter() {
        let yy = stream_aa::wrap(y as isize + c[1] as isize, ny);
        let zz = stream_aa::wrap(z as isize + c[2] as isize, nz);
        let nb = row(yy, zz);
        for (x, o) in ok.iter_mut().enumerate() {
            *o &= nb[stream_aa::wrap(x as isize + c[0] as isize, nx)].is_fluid();
        }
    }
    if !split {
        return if ok.iter().all(|&o| o) {
            vec![[0, nx as u32]]
        } else {
            Vec::new()
        };
    }
    let mut spans = Vec::new();
    let mut x = 0;
    while x < nx {
        if !ok[x] {
            x += 1;
            continue;
        }
        let a = x;
        while x < nx && ok[x] {
            x += 1;
        }
        spans.push([a as u32, x as u32]);
    }
    spans
}

// Raw state export/import for checkpoints.
mod state;

#[cfg(test)]
mod tests {
    use super::{direction_stride, Grid};
    use crate::{Bgk, CellFlag, D3Q19};

    /// The parallel rewrite reaches the same slots as the checked one-population
    /// accessors in both AA parities (next to a solid cell, whose links bounce back),
    /// and refuses a cell list that is out of order.
    #[test]
    fn par_rewrite_cells_matches_the_one_population_accessors() {
        let mut a = Grid::<D3Q19>::new([6, 5, 4]).unwrap();
        a.set_flag([2, 2, 2], CellFlag::SOLID).unwrap();
        let mut b = Grid::<D3Q19>::new([6, 5, 4]).unwrap();
        b.set_flag([2, 2, 2], CellFlag::SOLID).unwrap();
        let col = Bgk::new(0.8).unwrap();
        let cells = [1usize, 7, 13, 14, 15, 75, 119];
        for parity in 0..2 {
            if parity == 1 {
                a.step(&col);
                b.step(&col);
            }
            a.par_rewrite_cells(
                &cells,
                |&c| c,
                |&c, g| {
                    for (i, v) in g.iter_mut().enumerate() {
                        *v = 0.5 * *v + 1e-3 * (c * 19 + i) as f32;
                    }
                },
            )
            .unwrap();
            for &c in &cells {
                for i in 0..19 {
                    let v = b.shifted_population_at(c, i).unwrap();
                    b.set_shifted_population_at(c, i, 0.5 * v + 1e-3 * (c * 19 + i) as f32)
                        .unwrap();
                }
            }
            for c in 0..a.cells() {
                for i in 0..19 {
                    assert_eq!(
                        a.shifted_population_at(c, i).unwrap().to_bits(),
                        b.shifted_population_at(c, i).unwrap().to_bits(),
                        "parity {parity}, cell {c}, direction {i}"
                    );
                }
            }
        }
        assert!(a
            .par_rewrite_cells(&[7usize, 3], |&c| c, |_, _| {})
            .is_err());
        assert!(a
            .par_rewrite_cells(&[7usize, 7], |&c| c, |_, _| {})
            .is_err());
        assert!(a
            .par_rewrite_cells(&[a.cells()], |&c| c, |_, _| {})
            .is_err());
    }

    /// Every stride keeps vectors aligned, leaves room for N cells, wastes less than one
    /// L1 way, and puts the 19 D3Q19 streams of one x on 19 different L1 sets at least
    /// three sets apart (64 sets of 64-byte lines in a 4 KB way).
    #[test]
    fn direction_strides_spread_the_streams_over_the_l1_sets() {
        for bytes in [2, 4] {
            for n in [1, 7, 8, 1000, 1024, 4096, 1 << 24, 100_003] {
                let s = direction_stride(n, bytes);
                assert_eq!(s % 8, 0, "n {n}");
                assert!(s >= n && s - n < 4096 / bytes + 8, "n {n}: stride {s}");
                let mut sets: Vec<usize> = (0..19).map(|i| (i * s * bytes / 64) % 64).collect();
                sets.sort_unstable();
                for w in sets.windows(2) {
                    assert!(w[1] - w[0] >= 3, "n {n}, {bytes} B: sets {sets:?}");
                }
            }
        }
    }
}
