//! From run-time MF counts to the const generics `I`, `J` of
//! [`Slit2fnn`](crate::controller::Slit2fnn): the one table that every caller choosing
//! the grid at run time (a configuration file, the CLI, Python) goes through.

use crate::error::Error;

/// The MF counts per input that [`with_mf_grid`] accepts, each input
/// independently. 2 × 2 is the paper's grid; 3 and 5 are the ablations of
/// `docs/REPRODUCTION.md` (no gain in tracking); every allowed pair is one
/// more instance of the controller's code.
pub const MF_COUNTS: core::ops::RangeInclusive<usize> = 2..=5;

/// A computation generic over the MF grid, run by [`with_mf_grid`].
pub trait MfGrid {
    /// What it gives.
    type Output;
    /// Runs it with `I` MFs on the error and `J` on its rate.
    fn build<const I: usize, const J: usize>(self) -> Self::Output;
}

/// Runs `grid.build::<I, J>()` with `I = mfs_e` and `J = mfs_de`, both in
/// [`MF_COUNTS`]; other counts are [`Error::InvalidConfig`] naming
/// `mfs_e` or `mfs_de`.
///
/// ```
/// use it2fnn::{Config, MfGrid, Slit2fnn, with_mf_grid};
///
/// struct Rules;
/// impl MfGrid for Rules {
///     type Output = Result<usize, it2fnn::Error>;
///     fn build<const I: usize, const J: usize>(self) -> Self::Output {
///         let c = Slit2fnn::<f64, I, J>::new(Config::default())?;
///         Ok(c.params().f.len() * c.params().f[0].len())
///     }
/// }
/// assert_eq!(with_mf_grid(3, 5, Rules)??, 15);
/// assert!(with_mf_grid(6, 2, Rules).is_err());
/// # Ok::<(), it2fnn::Error>(())
/// ```
pub fn with_mf_grid<G: MfGrid>(mfs_e: usize, mfs_de: usize, grid: G) -> Result<G::Output, Error> {
    const ALLOWED: &str = "2 to 5 MFs per input";
    let bad = |field, value: usize| Error::InvalidConfig {
        field,
        value: value as f64,
        allowed: ALLOWED,
    };
    macro_rules! rate {
        ($i:literal) => {
            match mfs_de {
                2 => Ok(grid.build::<$i, 2>()),
                3 => Ok(grid.build::<$i, 3>()),
                4 => Ok(grid.build::<$i, 4>()),
                5 => Ok(grid.build::<$i, 5>()),
                n => Err(bad("mfs_de", n)),
            }
        };
    }
    match mfs_e {
        2 => rate!(2),
        3 => rate!(3),
        4 => rate!(4),
        5 => rate!(5),
        n => Err(bad("mfs_e", n)),
    }
}

/// Checks that `mfs_e` and `mfs_de` are both in [`MF_COUNTS`], with the
/// error [`with_mf_grid`] would give.
///
/// ```
/// assert!(it2fnn::check_mf_grid(3, 5).is_ok());
/// assert!(it2fnn::check_mf_grid(2, 9).is_err());
/// ```
pub fn check_mf_grid(mfs_e: usize, mfs_de: usize) -> Result<(), Error> {
    struct Counts;
    impl MfGrid for Counts {
        type Output = ();
        fn build<const I: usize, const J: usize>(self) {}
    }
    with_mf_grid(mfs_e, mfs_de, Counts)
}
