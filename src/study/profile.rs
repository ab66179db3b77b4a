//! A scenario's irregularity as a sampled profile (`railvib profile`): the band of wavelengths
//! the scenario's frequency band reaches at its speed, `λ = V/f`.

use super::Scenario;
use crate::error::{Error, Result};
use crate::profile::{Profile, ProfileSpec};
use std::path::Path;

/// The most points of a profile written to `profile.csv` (about 9 MB).
pub const MAX_PROFILE_POINTS: usize = 200_000;

impl Scenario {
    /// The profile of `length` m matching the scenario: wavelengths from `V / f_max_hz` to
    /// `min(V / f_min_hz, length)`, spacing `spacing` m or, by default, a quarter of the
    /// shortest wavelength.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] as [`ProfileSpec::validate`], or naming `length` when the
    /// profile would have more than [`MAX_PROFILE_POINTS`] points.
    pub fn profile_spec(&self, length: f64, spacing: Option<f64>) -> Result<ProfileSpec> {
        self.refuse_unused(super::Command::Profile)?;
        crate::error::positive("length", length)?;
        let a = &self.analysis;
        let lmin = self.speed / a.f_max_hz;
        let lmax = (self.speed / a.f_min_hz).min(length);
        let spec = ProfileSpec {
            length,
            spacing: spacing.unwrap_or(0.25 * lmin),
            wavelength_min: lmin,
            wavelength_max: lmax,
        };
        spec.validate()?;
        if spec.points() > MAX_PROFILE_POINTS {
            return Err(Error::InvalidParameter {
                name: "length",
                value: length,
                allowed: "at most 200000 points (length / spacing) in profile.csv: shorten the profile or widen the spacing",
            });
        }
        Ok(spec)
    }

    /// Sample `index` of the scenario's irregularity over `length` m for `seed`
    /// ([`crate::profile::sample`]).
    ///
    /// # Errors
    /// As [`profile_spec`](Self::profile_spec) and [`crate::profile::sample`].
    pub fn profile(
        &self,
        length: f64,
        spacing: Option<f64>,
        seed: u64,
        index: u64,
    ) -> Result<Profile> {
        let spec = self.profile_spec(length, spacing)?;
        crate::profile::sample(self.spectrum.as_dyn().as_ref(), &spec, seed, index)
    }
}

/// The file `railvib profile` writes ([`write_profile`]).
pub const OUTPUT_FILES: &[&str] = &["profile.csv"];

/// Writes `profile.csv` (`x_m,z_m`) into `dir`, atomically.
///
/// # Errors
/// [`Error::File`] naming the path when it cannot be written.
pub fn write_profile(dir: &Path, profile: &Profile) -> Result<()> {
    let body = super::output::csv_columns(
        &["x_m", "z_m"],
        &profile.x,
        std::slice::from_ref(&profile.z),
    );
    super::output::write_atomic(&dir.join("profile.csv"), body.as_bytes())
}
