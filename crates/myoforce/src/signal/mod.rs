//! Processing of sampled coordinate time series into the drivers of the frames (dissertation
//! 2.6.7): [`drivers`] (a trial's coordinates, filtered and differentiated, per frame),
//! [`filter`] (zero-lag Butterworth low-pass, OpenSim's padding and low-pass filter), [`spline`]
//! (OpenSim's quintic spline fit), [`differences`] (central difference quotients), [`series`]
//! (the checks of a sampled series), [`chunks`] (the drivers of a long trial one chunk of
//! frames at a time).

pub mod chunks;
pub mod differences;
pub mod drivers;
pub mod filter;
pub mod series;
pub mod spline;

pub use differences::central_differences;
pub use filter::{lowpass_butterworth_zero_lag, lowpass_iir_opensim, pad_odd_reflection};
pub use series::SignalError;
pub use spline::{QuinticFit, QuinticSpline};

#[cfg(test)]
mod tests;
