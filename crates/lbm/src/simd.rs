//! Portable 8-wide single-precision vector and the `Real` abstraction that lets one
//! collision routine run on one cell (`f32`) or on eight cells of a row (`F8`).
//!
//! With AVX (`target-cpu=native` on x86-64) `F8` wraps one `__m256` register and its
//! operators are the AVX instructions; elsewhere it is a `[f32; 8]` with lane-wise
//! loops. A plain array was as fast as intrinsics for BGK in the probe of
//! lbm-cpu-performance.md but 38 % slower for the heavy collisions: LLVM splits an
//! array into scalars and has to re-vectorise them, and in a long operator it
//! spilled lanes instead. Both implementations perform exactly the same IEEE operation
//! per lane (fused multiply-add only where the target has FMA, for `f32` too), which is
//! why the scalar oracle and the vector kernel agree bit for bit.

use crate::storage::Storage;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Eight single-precision lanes (eight consecutive cells of an x row).
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F8(imp::Lanes);

impl F8 {
    /// The vector holding `a[k]` in lane k.
    #[inline(always)]
    pub fn from_array(a: [f32; 8]) -> F8 {
        F8(imp::from_array(a))
    }
    /// The lanes as an array.
    #[inline(always)]
    pub fn to_array(self) -> [f32; 8] {
        imp::to_array(self.0)
    }
}

impl std::fmt::Debug for F8 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("F8").field(&self.to_array()).finish()
    }
}

impl PartialEq for F8 {
    fn eq(&self, o: &F8) -> bool {
        self.to_array() == o.to_array()
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[allow(unused_unsafe)]
mod imp {
    use std::arch::x86_64::*;
    pub type Lanes = __m256;
    #[inline(always)]
    pub fn from_array(a: [f32; 8]) -> Lanes {
        // SAFETY: both are 32 bytes of eight f32 lanes in order.
        unsafe { std::mem::transmute::<[f32; 8], __m256>(a) }
    }
    #[inline(always)]
    pub fn to_array(v: Lanes) -> [f32; 8] {
        // SAFETY: as in from_array.
        unsafe { std::mem::transmute::<__m256, [f32; 8]>(v) }
    }
    // SAFETY (all below): the module exists only when AVX is enabled for the build.
    #[inline(always)]
    pub fn splat(x: f32) -> Lanes {
        unsafe { _mm256_set1_ps(x) }
    }
    #[inline(always)]
    pub fn add(a: Lanes, b: Lanes) -> Lanes {
        unsafe { _mm256_add_ps(a, b) }
    }
    #[inline(always)]
    pub fn sub(a: Lanes, b: Lanes) -> Lanes {
        unsafe { _mm256_sub_ps(a, b) }
    }
    #[inline(always)]
    pub fn mul(a: Lanes, b: Lanes) -> Lanes {
        unsafe { _mm256_mul_ps(a, b) }
    }
    #[inline(always)]
    pub fn div(a: Lanes, b: Lanes) -> Lanes {
        unsafe { _mm256_div_ps(a, b) }
    }
    /// Flips the sign bit, as scalar negation does.
    #[inline(always)]
    pub fn neg(a: Lanes) -> Lanes {
        unsafe { _mm256_xor_ps(a, _mm256_set1_ps(-0.0)) }
    }
    /// Clears the sign bit, as `f32::abs` does.
    #[inline(always)]
    pub fn abs(a: Lanes) -> Lanes {
        unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), a) }
    }
    #[inline(always)]
    pub fn sqrt(a: Lanes) -> Lanes {
        unsafe { _mm256_sqrt_ps(a) }
    }
    /// `if a > b { a } else { b }` per lane, NaN and ±0 included: vmaxps returns its
    /// second operand unless the first is greater.
    #[inline(always)]
    pub fn max(a: Lanes, b: Lanes) -> Lanes {
        unsafe { _mm256_max_ps(a, b) }
    }
    #[inline(always)]
    pub fn mul_add(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
        #[cfg(target_feature = "fma")]
        unsafe {
            _mm256_fmadd_ps(a, b, c)
        }
        #[cfg(not(target_feature = "fma"))]
        {
            add(mul(a, b), c)
        }
    }
    /// # Safety
    /// `p .. p + 8` valid for reads.
    #[inline(always)]
    pub unsafe fn load(p: *const f32) -> Lanes {
        _mm256_loadu_ps(p)
    }
    /// # Safety
    /// `p .. p + 8` valid for writes.
    #[inline(always)]
    pub unsafe fn store(p: *mut f32, v: Lanes) {
        _mm256_storeu_ps(p, v)
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
mod imp {
    pub type Lanes = [f32; 8];
    #[inline(always)]
    pub fn from_array(a: [f32; 8]) -> Lanes {
        a
    }
    #[inline(always)]
    pub fn to_array(v: Lanes) -> [f32; 8] {
        v
    }
    #[inline(always)]
    pub fn splat(x: f32) -> Lanes {
        [x; 8]
    }
    #[inline(always)]
    fn map2(a: Lanes, b: Lanes, f: impl Fn(f32, f32) -> f32) -> Lanes {
        std::array::from_fn(|k| f(a[k], b[k]))
    }
    #[inline(always)]
    pub fn add(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x + y)
    }
    #[inline(always)]
    pub fn sub(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x - y)
    }
    #[inline(always)]
    pub fn mul(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x * y)
    }
    #[inline(always)]
    pub fn div(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x / y)
    }
    #[inline(always)]
    pub fn neg(a: Lanes) -> Lanes {
        a.map(|x| -x)
    }
    #[inline(always)]
    pub fn abs(a: Lanes) -> Lanes {
        a.map(f32::abs)
    }
    #[inline(always)]
    pub fn sqrt(a: Lanes) -> Lanes {
        a.map(f32::sqrt)
    }
    #[inline(always)]
    pub fn max(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| if x > y { x } else { y })
    }
    #[inline(always)]
    pub fn mul_add(a: Lanes, b: Lanes, c: Lanes) -> Lanes {
        std::array::from_fn(|k| super::fma32(a[k], b[k], c[k]))
    }
    /// # Safety
    /// `p .. p + 8` valid for reads.
    #[inline(always)]
    pub unsafe fn load(p: *const f32) -> Lanes {
        std::ptr::read_unaligned(p as *const Lanes)
    }
    /// # Safety
    /// `p .. p + 8` valid for writes.
    #[inline(always)]
    pub unsafe fn store(p: *mut f32, v: Lanes) {
        std::ptr::write_unaligned(p as *mut Lanes, v)
    }
}

/// Arithmetic the collision operators need, for one lane (`f32`) or eight (`F8`).
pub trait Real:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Number of cells processed at once.
    const LANES: usize;
    /// All lanes equal to `v`.
    fn splat(v: f32) -> Self;
    /// The constant `x` in this type's precision (rounded to nearest for f32 lanes,
    /// exact for f64), so operators can write their coefficients in f64 once.
    #[inline(always)]
    fn lit(x: f64) -> Self {
        Self::splat(x as f32)
    }
    /// Lane-wise absolute value.
    fn abs(self) -> Self;
    /// `self * a + b`, fused when the target has FMA (same choice for every `Real`).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// Lane-wise square root (IEEE correctly rounded).
    fn sqrt(self) -> Self;
    /// Lane-wise maximum.
    fn max(self, o: Self) -> Self;
    /// Value of lane `k`.
    fn lane(self, k: usize) -> f32;
    /// Sets lane `k`.
    fn set_lane(&mut self, k: usize, v: f32);
    /// Loads `LANES` consecutive stored populations from `p` (decoded to f32).
    ///
    /// # Safety
    /// `p .. p + LANES` must be valid for reads.
    unsafe fn load<S: Storage>(p: *const S) -> Self;
    /// Stores `LANES` consecutive populations to `p` (encoded).
    ///
    /// # Safety
    /// `p .. p + LANES` must be valid for writes.
    unsafe fn store<S: Storage>(self, p: *mut S);
}

#[inline(always)]
fn fma32(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

impl Real for f32 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        fma32(self, a, b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn lane(self, _k: usize) -> f32 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _k: usize, v: f32) {
        *self = v;
    }
    #[inline(always)]
    unsafe fn load<S: Storage>(p: *const S) -> Self {
        (*p).decode()
    }
    #[inline(always)]
    unsafe fn store<S: Storage>(self, p: *mut S) {
        *p = S::encode(self);
    }
}

/// Double precision, one lane: for f64 reference runs of the same operator code
/// (storage still holds f32; loads widen, stores round).
impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v as f64
    }
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        #[cfg(target_feature = "fma")]
        {
            f64::mul_add(self, a, b)
        }
        #[cfg(not(target_feature = "fma"))]
        {
            self * a + b
        }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn lane(self, _k: usize) -> f32 {
        self as f32
    }
    #[inline(always)]
    fn set_lane(&mut self, _k: usize, v: f32) {
        *self = v as f64;
    }
    #[inline(always)]
    unsafe fn load<S: Storage>(p: *const S) -> Self {
        (*p).decode() as f64
    }
    #[inline(always)]
    unsafe fn store<S: Storage>(self, p: *mut S) {
        *p = S::encode(self as f32);
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8(imp::$f(self.0, o.0))
            }
        }
    };
}
lanewise!(Add, add);
lanewise!(Sub, sub);
lanewise!(Mul, mul);
lanewise!(Div, div);

impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        F8(imp::neg(self.0))
    }
}

impl Real for F8 {
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        F8(imp::splat(v))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        F8(imp::mul_add(self.0, a.0, b.0))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F8(imp::abs(self.0))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F8(imp::sqrt(self.0))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        F8(imp::max(self.0, o.0))
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        self.to_array()[k]
    }
    #[inline(always)]
    fn set_lane(&mut self, k: usize, v: f32) {
        let mut a = self.to_array();
        a[k] = v;
        *self = F8::from_array(a);
    }
    #[inline(always)]
    unsafe fn load<S: Storage>(p: *const S) -> Self {
        S::load8(p)
    }
    #[inline(always)]
    unsafe fn store<S: Storage>(self, p: *mut S) {
        S::store8(p, self)
    }
}

/// Raw f32 vector load and store for `Storage for f32`.
///
/// # Safety
/// `p .. p + 8` valid for reads.
#[inline(always)]
pub(crate) unsafe fn load_f32(p: *const f32) -> F8 {
    F8(imp::load(p))
}

/// # Safety
/// `p .. p + 8` valid for writes.
#[inline(always)]
pub(crate) unsafe fn store_f32(p: *mut f32, v: F8) {
    imp::store(p, v.0)
}
