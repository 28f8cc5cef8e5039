//! `clutch-hw`: the hardware adapter process. It drives a robot (the simulated robot, the
//! mock Franka driver, or a real Panda/FR3 over FCI) at 1 kHz and talks to the executive over
//! iceoryx2.

use std::path::PathBuf;
use std::process::ExitCode;

use hw::HwError;
use hw::adapter::{AdapterReport, run};
use hw::config::{DriverKind, HwConfig, LimitsName, READY};
use hw::driver::franka::FrankaDriver;
use hw::driver::mock::MockDriver;
use hw::driver::scene_camera::SceneCamera;
use hw::driver::sim::{SimConfig, SimDriver};
use sim::Scene;

const USAGE: &str = "usage: clutch-hw --driver sim|mock|franka [--config FILE] [--cell FILE] [--scene FILE] [--camera sim:SCENE] [--no-masks] \
[--fault CYCLE:estop|reflex|collision|link|frozen|frame]... [--robot HOST] [--robot-limits robot|panda] [--no-gripper] [--realtime PRIORITY] [--cycles N]";

fn parse() -> Result<HwConfig, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // The file first, so that flags override it wherever they stand.
    let mut config = match args.iter().position(|a| a == "--config") {
        Some(i) => {
            let path = args
                .get(i + 1)
                .ok_or_else(|| format!("--config needs a value\n{USAGE}"))?;
            HwConfig::load(&PathBuf::from(path)).map_err(|e| e.to_string())?
        }
        None => HwConfig::default(),
    };
    let mut args = args.into_iter();
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value\n{USAGE}"))
        };
        fn number<T: std::str::FromStr>(name: &str, v: &str) -> Result<T, String>
        where
            T::Err: std::fmt::Display,
        {
            v.parse().map_err(|e| format!("{name} {v}: {e}"))
        }
        match a.as_str() {
            "--config" => {
                value("--config")?;
            }
            "--driver" => {
                config.driver = Some(match value("--driver")?.as_str() {
                    "sim" => DriverKind::Sim,
                    "mock" => DriverKind::Mock,
                    "franka" => DriverKind::Franka,
                    other => return Err(format!("unknown driver {other}; sim, mock or franka")),
                })
            }
            "--scene" => config.sim.scene = Some(PathBuf::from(value("--scene")?)),
            "--cell" => config.cell = Some(PathBuf::from(value("--cell")?)),
            "--no-masks" => config.sim.camera_masks = false,
            "--camera" => {
                let source = value("--camera")?;
                let scene = source.strip_prefix("sim:").ok_or_else(|| {
                    format!("--camera {source}: unknown source; sim:SCENE renders a scene file")
                })?;
                config.camera_scene = Some(PathBuf::from(scene));
            }
            "--robot" => config.franka.robot = Some(value("--robot")?),
            "--robot-limits" => {
                config.franka.limits = match value("--robot-limits")?.as_str() {
                    "robot" => LimitsName::Robot,
                    "panda" => LimitsName::Panda,
                    other => return Err(format!("--robot-limits {other}: robot or panda")),
                }
            }
            "--no-gripper" => config.franka.gripper = false,
            "--fault" => config.add_fault(&value("--fault")?)?,
            "--realtime" => {
                config.realtime_priority = Some(number("--realtime", &value("--realtime")?)?)
            }
            "--cycles" => config.cycles = Some(number("--cycles", &value("--cycles")?)?),
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    config.check()?;
    if config.driver.is_none() {
        return Err(format!("--driver is required\n{USAGE}"));
    }
    if config.driver != Some(DriverKind::Sim) && config.sim.scene.is_some() {
        return Err(
            "--scene is for --driver sim; the mock and franka drivers have no objects (a camera on a scene: --camera sim:SCENE)"
                .into(),
        );
    }
    if config.driver != Some(DriverKind::Franka) && config.franka.robot.is_some() {
        return Err("--robot is for --driver franka".into());
    }
    if config.driver == Some(DriverKind::Franka) && !config.faults.is_empty() {
        return Err("--fault is for the sim and mock drivers; a real robot has its own".into());
    }
    if config.driver == Some(DriverKind::Sim) && config.camera_scene.is_some() {
        return Err(
            "--camera is for --driver mock; the simulated robot's camera sees its own world".into(),
        );
    }
    Ok(config)
}

fn start(config: &HwConfig) -> Result<AdapterReport, HwError> {
    match config.driver.expect("checked") {
        DriverKind::Mock => {
            let mut driver = MockDriver::new(config.mock_config());
            if let Some(camera) = scene_camera(config)? {
                driver = driver.with_camera(camera);
            }
            run(driver, &config.adapter(), || {
                eprintln!("clutch-hw: mock robot ready")
            })
        }
        DriverKind::Franka => {
            let franka = config.franka_config().map_err(HwError::Config)?;
            let rt_kernel =
                std::fs::read_to_string("/sys/kernel/realtime").is_ok_and(|s| s.trim() == "1");
            match (config.realtime_priority, rt_kernel) {
                (None, _) => eprintln!(
                    "clutch-hw: franka: not real-time (no --realtime): fine for franka-sim, not for a real arm"
                ),
                (Some(_), false) => eprintln!(
                    "clutch-hw: franka: this kernel is not PREEMPT_RT: the loop may miss the robot's cycles (docs/hw.md)"
                ),
                (Some(_), true) => {}
            }
            let mut driver = FrankaDriver::connect(&franka)?;
            if let Some(camera) = scene_camera(config)? {
                driver = driver.with_camera(camera);
            }
            let about = driver.describe();
            run(driver, &config.adapter(), || {
                eprintln!("clutch-hw: franka robot at {} ready: {about}", franka.host)
            })
        }
        DriverKind::Sim => {
            let scene = match &config.sim.scene {
                Some(path) => Scene::load(path).map_err(|e| HwError::Config(e.to_string()))?,
                None => Scene::empty(),
            };
            let driver = SimDriver::new(SimConfig {
                scene,
                start: config.start.unwrap_or(READY),
                physics_every: config.sim.physics_every,
                camera_noise: config.sim.camera_noise,
                camera_masks: config.sim.camera_masks,
                camera: config.camera()?,
                faults: config.fault_schedule(),
            })?;
            run(driver, &config.adapter(), || {
                eprintln!("clutch-hw: simulated robot ready")
            })
        }
    }
}

/// The wrist camera on `config`'s scene file, if it names one.
fn scene_camera(config: &HwConfig) -> Result<Option<SceneCamera>, HwError> {
    let Some(path) = &config.camera_scene else {
        return Ok(None);
    };
    let scene = Scene::load(path).map_err(|e| HwError::Config(e.to_string()))?;
    SceneCamera::new(
        &scene,
        config.camera()?,
        config.sim.camera_noise,
        config.sim.camera_masks,
    )
    .map(Some)
}

fn main() -> ExitCode {
    hw::service::quiet_iceoryx2();
    let config = match parse() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match start(&config) {
        Ok(report) => {
            eprintln!(
                "clutch-hw: {} cycles, {} overruns (cycles started ≥ 1 ms late), {} stale nodes removed at start",
                report.cycles, report.overruns, report.stale_nodes_removed
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
