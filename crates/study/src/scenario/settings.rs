//! One range check per setting, shared by the scenario loader (which names the key) and the
//! command-line overrides (which name the flag).

/// A setting out of range: its value and what it must be.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{value}: expected {expected}")]
pub struct SettingError {
    /// The offending value.
    pub value: String,
    /// What the setting must be.
    pub expected: String,
}

fn err(value: impl ToString, expected: impl Into<String>) -> SettingError {
    SettingError {
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// A finite value > 0 (in `unit`).
pub fn positive(value: f64, unit: &str) -> Result<f64, SettingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(err(value, format!("a finite value > 0 {unit}").trim_end()))
    }
}

/// A finite time, s.
pub fn time(value: f64) -> Result<f64, SettingError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(err(value, "a finite time"))
    }
}

/// A finite value >= 0.
pub fn non_negative(value: f64) -> Result<f64, SettingError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(err(value, "a finite value >= 0"))
    }
}

/// A run's duration, s.
pub fn duration(value: f64) -> Result<f64, SettingError> {
    positive(value, "s")
}

/// A control rate, Hz, whose period fits in `duration`; returns the period, s.
pub fn control_rate(rate: f64, duration: f64) -> Result<f64, SettingError> {
    let rate = positive(rate, "Hz")?;
    if 1.0 / rate > duration {
        return Err(err(
            rate,
            format!("a rate whose period fits in the duration ({duration} s)"),
        ));
    }
    Ok(1.0 / rate)
}

/// A recording (or display) rate, Hz, at most the control rate; returns the decimation: record
/// every k-th control sample.
pub fn record_rate(rate: f64, control_period: f64) -> Result<usize, SettingError> {
    let rate = positive(rate, "Hz")?;
    let control_rate = 1.0 / control_period;
    if rate > control_rate * (1.0 + 1e-9) {
        return Err(err(
            rate,
            format!("at most the control rate ({control_rate} Hz)"),
        ));
    }
    Ok((control_rate / rate).round().max(1.0) as usize)
}

/// A plant's largest step, s, at most the control period.
pub fn plant_step(step: f64, control_period: f64) -> Result<f64, SettingError> {
    let step = positive(step, "s")?;
    if step > control_period * (1.0 + 1e-9) {
        return Err(err(
            step,
            format!("at most the control period ({control_period} s)"),
        ));
    }
    Ok(step)
}

/// `--inertia-from-geometry` as the command lines write it: a density in kg/m^3 (`1000`, the
/// density of water and MuJoCo's default), or `mass=KG`, a total mass spread over the estimated
/// links by volume ([`dynamics::InertiaFromGeometry`]).
pub fn inertia_from_geometry(text: &str) -> Result<dynamics::InertiaFromGeometry, SettingError> {
    let expected = "a density in kg/m^3 (as 1000) or mass=KG (a total mass, kg)";
    let t = text.trim();
    let mode = match t.strip_prefix("mass=") {
        Some(kg) => kg
            .trim()
            .parse()
            .map(dynamics::InertiaFromGeometry::TotalMass),
        None => t.parse().map(dynamics::InertiaFromGeometry::Density),
    }
    .map_err(|_| err(text, expected))?;
    mode.check().map_err(|why| err(text, &why))?;
    Ok(mode)
}

/// A joint lock as the command lines write it, `NAME=VALUE` (VALUE in rad or m, finite).
pub fn joint_lock(text: &str) -> Result<(String, f64), SettingError> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| err(text, "NAME=VALUE (a joint name and its position, rad or m)"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(err(text, "NAME=VALUE with a joint name before `=`"));
    }
    let value: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| err(text, "NAME=VALUE with a finite number after `=`"))?;
    Ok((name.to_string(), value))
}
