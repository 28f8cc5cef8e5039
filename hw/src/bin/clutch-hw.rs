//! `clutch-hw`: the hardware adapter process. It drives a robot (the mock Franka driver, or
//! the simulated robot) at 1 kHz and talks to the executive over iceoryx2.

use std::process::ExitCode;

use hw::adapter::{AdapterConfig, run};
use hw::driver::mock::{Fault, MockConfig, MockDriver};

const USAGE: &str = "usage: clutch-hw --driver mock [--fault CYCLE:estop|reflex|frozen]... [--watchdog-ms N] [--cycles N]";

fn parse() -> Result<(MockConfig, AdapterConfig), String> {
    let mut args = std::env::args().skip(1);
    let mut driver = None;
    let mut mock = MockConfig::default();
    let mut config = AdapterConfig::default();
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--driver" => driver = Some(value("--driver")?),
            "--fault" => {
                let v = value("--fault")?;
                let (cycle, kind) = v
                    .split_once(':')
                    .ok_or_else(|| format!("--fault {v}: expected CYCLE:KIND"))?;
                let cycle: u64 = cycle.parse().map_err(|e| format!("--fault {v}: {e}"))?;
                let fault = match kind {
                    "estop" => Fault::EmergencyStop,
                    "reflex" => Fault::Reflex,
                    "frozen" => Fault::Frozen,
                    other => {
                        return Err(format!(
                            "--fault {v}: unknown fault {other}; estop, reflex or frozen"
                        ));
                    }
                };
                mock.faults.push((cycle, fault));
            }
            "--watchdog-ms" => {
                let v = value("--watchdog-ms")?;
                config.watchdog_cycles =
                    v.parse().map_err(|e| format!("--watchdog-ms {v}: {e}"))?;
            }
            "--cycles" => {
                let v = value("--cycles")?;
                config.max_cycles = Some(v.parse().map_err(|e| format!("--cycles {v}: {e}"))?);
            }
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    match driver.as_deref() {
        Some("mock") => Ok((mock, config)),
        Some("sim") => Err("--driver sim is not built yet; use --driver mock".into()),
        Some(other) => Err(format!("unknown driver {other}; mock or sim")),
        None => Err(format!("--driver is required\n{USAGE}")),
    }
}

fn main() -> ExitCode {
    let (mock, config) = match parse() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match run(MockDriver::new(mock), &config) {
        Ok(report) => {
            eprintln!(
                "clutch-hw: {} cycles, {} missed deadlines, {} stale nodes removed at start",
                report.cycles, report.missed_deadlines, report.stale_nodes_removed
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
