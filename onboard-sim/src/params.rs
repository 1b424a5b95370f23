//! The simulated vehicle's configuration: the plant's parameters (`hexa_plant::params`,
//! re-exported here), the firmware's, the link and the seed. `validate` refuses what
//! would make the simulation meaningless (negative mass, zero rates, NaN) with an error
//! that names the parameter.

pub use hexa_firmware::params::{
    AttitudeEstimator, Check, FirmwareParams, Gains, InertialParams, ParamError,
};
pub use hexa_plant::params::{CameraMode, PlantParams, SensorParams};

/// Every parameter problem found, in the order checked (never empty).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", list(.0))]
pub struct ParamErrors(pub Vec<ParamError>);

fn list(errors: &[ParamError]) -> String {
    let lines: Vec<String> = errors.iter().map(ParamError::to_string).collect();
    lines.join("; ")
}

impl ParamErrors {
    /// The first problem (there is always one).
    pub fn first(&self) -> Option<&ParamError> {
        self.0.first()
    }
}

/// An invalid camera scene as the one problem found.
impl From<hexa_plant::camera::SceneParamError> for ParamErrors {
    fn from(e: hexa_plant::camera::SceneParamError) -> ParamErrors {
        ParamErrors(vec![e.into()])
    }
}

/// Everything needed to build a [`crate::Vehicle`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleConfig {
    pub plant: PlantParams,
    pub sensors: SensorParams,
    pub firmware: FirmwareParams,
    /// Baud, strictness and checksums of the serial link.
    pub link: hexa_firmware::LinkConfig,
    /// Seed of every noise source.
    pub seed: u64,
}

impl VehicleConfig {
    /// Every problem found, plant, sensors, link and firmware alike.
    pub fn validate(&self) -> Result<(), ParamErrors> {
        let mut errors = Vec::new();
        let mut sink = |e| errors.push(e);
        let mut c = Check::new(&mut sink);
        self.plant.check(&mut c);
        self.sensors.check(&mut c);
        let (lo, hi) = hexa_protocol::serial::BAUD_RANGE.into_inner();
        c.between("link.baud", f64::from(self.link.baud), lo.into(), hi.into());
        self.firmware.check(&mut c);
        if errors.is_empty() {
            Ok(())
        } else {
            Err(ParamErrors(errors))
        }
    }
}

/// The firmware's attitude filter as the command lines name it (`--estimator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum EstimatorArg {
    /// Accelerometer low-passed in an almost-inertial frame, bias estimated at rest and
    /// in motion, magnetometer for heading only (VQF's structure): the flight default.
    #[default]
    Inertial,
    /// The thesis's DCM complementary filter (eq 3.11 ff.), kept for comparison.
    Dcm,
}

impl From<EstimatorArg> for AttitudeEstimator {
    fn from(a: EstimatorArg) -> AttitudeEstimator {
        match a {
            EstimatorArg::Inertial => AttitudeEstimator::Inertial,
            EstimatorArg::Dcm => AttitudeEstimator::Dcm,
        }
    }
}

/// What the camera hands the onboard computer as the command lines name it
/// (`--camera`, docs/VEHICLE.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum CameraArg {
    /// The plant renders 640×480 RGB-D frames and the firmware's vision pipeline finds
    /// the target in them (SPEC §8): the default everywhere.
    #[default]
    Rendered,
    /// The plant hands over the target's pixel centre and distance with noise, as the
    /// pipeline would report them: thousands of times faster than real time, for long
    /// headless runs and benchmarks.
    Model,
}

impl From<CameraArg> for CameraMode {
    fn from(a: CameraArg) -> CameraMode {
        match a {
            CameraArg::Rendered => CameraMode::Rendered,
            CameraArg::Model => CameraMode::Model,
        }
    }
}
