//! Spectral estimation for checking the environment models against their formulas: an in-place radix-2 FFT and
//! Welch's averaged periodogram (Hann window, 50 % overlap, mean removed per segment).
//!
//! Convention, shared with the analytic spectra of [`crate::wind`] and [`crate::sea`]: one-sided power spectral
//! densities over the angular frequency ω ≥ 0 in rad/s, so that `∫₀^∞ Φ(ω) dω` is the variance.

use std::f64::consts::PI;

/// In-place complex FFT (forward, unnormalised) of `re`/`im`, whose common length must be a power of two.
pub fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    assert!(n.is_power_of_two() && im.len() == n, "fft length {n}");
    // bit reversal
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        let (ws, wc) = ang.sin_cos();
        for start in (0..n).step_by(len) {
            let (mut cr, mut ci) = (1.0f64, 0.0f64);
            for k in 0..len / 2 {
                let a = start + k;
                let b = a + len / 2;
                let tr = re[b] * cr - im[b] * ci;
                let ti = re[b] * ci + im[b] * cr;
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
                let ncr = cr * wc - ci * ws;
                ci = cr * ws + ci * wc;
                cr = ncr;
            }
        }
        len <<= 1;
    }
}

/// A one-sided spectral estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Angular frequencies of the bins (rad/s), from the first non-zero bin to Nyquist.
    pub omega_radps: Vec<f64>,
    /// One-sided PSD at each bin, in (signal unit)² per rad/s.
    pub psd: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
}

/// Welch's estimate of the one-sided PSD of `x` sampled every `dt_s`, with segments of `segment_len` samples (a
/// power of two), a Hann window and 50 % overlap.
pub fn welch(x: &[f64], dt_s: f64, segment_len: usize) -> Spectrum {
    let n = segment_len;
    assert!(
        n.is_power_of_two() && n >= 8 && x.len() >= n,
        "welch: {n} / {}",
        x.len()
    );
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 * (1.0 - (2.0 * PI * i as f64 / n as f64).cos()))
        .collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; n / 2 + 1];
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    let mut segments = 0;
    let mut start = 0;
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for i in 0..n {
            re[i] = (seg[i] - mean) * window[i];
            im[i] = 0.0;
        }
        fft(&mut re, &mut im);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += re[k] * re[k] + im[k] * im[k];
        }
        segments += 1;
        start += n / 2;
    }
    let fs = 1.0 / dt_s;
    // per Hz, one-sided: 2 |X|² / (fs Σw²); per rad/s: divide by 2π
    let scale = 2.0 / (fs * w2 * segments as f64) / (2.0 * PI);
    let d_omega = 2.0 * PI * fs / n as f64;
    let omega_radps = (1..=n / 2).map(|k| k as f64 * d_omega).collect();
    let psd = (1..=n / 2)
        .map(|k| acc[k] * scale * if k == n / 2 { 0.5 } else { 1.0 })
        .collect();
    Spectrum {
        omega_radps,
        psd,
        segments,
    }
}

/// Sample mean and (population) variance.
pub fn mean_variance(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n;
    (m, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn fft_of_a_cosine_has_two_lines() {
        let n = 64;
        let mut re: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * 5.0 * i as f64 / n as f64).cos())
            .collect();
        let mut im = vec![0.0; n];
        fft(&mut re, &mut im);
        for k in 0..n {
            let mag = (re[k] * re[k] + im[k] * im[k]).sqrt();
            let expect = if k == 5 || k == n - 5 {
                n as f64 / 2.0
            } else {
                0.0
            };
            assert!((mag - expect).abs() < 1e-9, "bin {k}: {mag}");
        }
    }

    #[test]
    fn white_noise_has_a_flat_psd_of_variance_over_nyquist() {
        // discrete white noise of variance s² sampled at dt has one-sided PSD s² dt / π per rad/s
        let dt = 0.01;
        let mut r = Rng::new(3);
        let x: Vec<f64> = (0..1 << 16).map(|_| 2.0 * r.normal()).collect();
        let sp = welch(&x, dt, 1024);
        let expect = 4.0 * dt / PI;
        let mean_psd = sp.psd[10..500].iter().sum::<f64>() / 490.0;
        assert!(
            (mean_psd / expect - 1.0).abs() < 0.02,
            "{mean_psd} vs {expect}"
        );
        let integral: f64 = sp.psd.iter().sum::<f64>() * sp.omega_radps[0];
        assert!((integral / 4.0 - 1.0).abs() < 0.03, "{integral}");
    }
}
