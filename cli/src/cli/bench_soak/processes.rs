//! The soak's processes — `clutch serve --connect`, an adapter per round — and one round:
//! the clear order under its fault, then the look.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use executive::adapter_process::AdapterProcess;
use executive::operator::client::Operator;
use executive::operator::messages::{OperatorAction, OperatorRequest};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use sim::scene::generate::{GenerateConfig, generate};

use super::super::common::CliError;
use super::rounds::{FAULTS, Memory, Round, SoakBenchArgs, SoakFault, round_line};
use super::watch::{Counts, Injector, Resident, Resources, resident, resources};

/// The soak's processes and settings.
pub(super) struct Soak<'a> {
    pub(super) args: &'a SoakBenchArgs,
    pub(super) dir: PathBuf,
    pub(super) cell_file: PathBuf,
    pub(super) table: kinematics::workspace::Table,
    pub(super) adapter: Option<AdapterProcess>,
    pub(super) serve: Option<Serve>,
    pub(super) rng: ChaCha8Rng,
}

/// `clutch serve --connect` as a child process: SIGTERM and reaped on drop.
pub(super) struct Serve(Child);

impl Drop for Serve {
    fn drop(&mut self) {
        // SAFETY: signalling our own child process.
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

pub(super) type Rounds = (Vec<Round>, Memory, [Resources; 2]);

impl Soak<'_> {
    pub(super) fn rounds(&mut self) -> Result<Rounds, CliError> {
        let started = Instant::now();
        let mut rounds = Vec::new();
        let mut adapter_first = [0; 2];
        let mut adapter_last = [0; 2];
        let mut serve = [Resident::default(); 2];
        let mut serve_max_kib = 0;
        let mut during: Option<[Resources; 2]> = None;
        let mut round = 0;
        while started.elapsed().as_secs_f64() < self.args.minutes * 60.0 || round == 0 {
            let fault = FAULTS[round % FAULTS.len()];
            let fault_at = self.rng.random_range(3.0..15.0);
            let scene_seed = self.args.seed + round as u64;
            let scene = self.scene(scene_seed)?;
            self.start_adapter(&scene, fault.adapter_fault().map(|f| (fault_at, f)))?;
            let operator = self.operator()?;
            let now = resources();
            during = Some(match during {
                None => [now; 2],
                Some([lo, hi]) => [lo.min(now), hi.max(now)],
            });
            let adapter_kib = resident(self.adapter_pid()).total_kib;
            if round == 0 {
                adapter_first[0] = adapter_kib;
            }
            adapter_last[0] = adapter_kib;
            let r = self.round(&operator, &scene, scene_seed, fault, fault_at)?;
            adapter_last[1] = resident(self.adapter_pid()).total_kib;
            serve[1] = r.serve_memory;
            serve_max_kib = serve_max_kib.max(serve[1].total_kib);
            if round == 0 {
                adapter_first[1] = adapter_last[1];
                serve[0] = serve[1];
            }
            if !self.args.json {
                eprintln!("{}", round_line(round, &r));
            }
            let hung = r.hung;
            rounds.push(r);
            round += 1;
            if hung {
                break;
            }
        }
        let memory = Memory {
            serve,
            serve_max_kib,
            adapter_first_round_kib: adapter_first,
            adapter_last_round_kib: adapter_last,
        };
        Ok((rounds, memory, during.unwrap_or([resources(); 2])))
    }

    /// The generated scene of `seed` on the cell's table, written to the soak's folder.
    fn scene(&self, seed: u64) -> Result<PathBuf, CliError> {
        let scene = generate(&GenerateConfig {
            table: self.table.clone(),
            ..GenerateConfig::new(seed, self.args.objects)
        })?;
        let path = self.dir.join(format!("scene-{seed}.json"));
        scene.save(&path)?;
        Ok(path)
    }

    /// A new `clutch-hw --driver sim` on `scene` (the old one stopped first), with the
    /// fault `(at s, name)` if any, once it publishes states; then `clutch serve --connect`
    /// if it is not running.
    fn start_adapter(&mut self, scene: &Path, fault: Option<(f64, &str)>) -> Result<(), CliError> {
        self.adapter = None;
        let mut args: Vec<String> = vec!["--driver".into(), "sim".into()];
        args.extend(["--scene".into(), path_arg(scene)?]);
        args.extend(["--cell".into(), path_arg(&self.cell_file)?]);
        if let Some((at, name)) = fault {
            // Cycles of 1 ms from the adapter's start; the order starts within a second.
            args.extend(["--fault".into(), format!("{}:{name}", (at * 1000.0) as u64)]);
        }
        self.adapter = Some(AdapterProcess::start(&args, true)?);
        // As an operator would: orders once the adapter publishes the robot's states.
        let deadline = Instant::now() + Duration::from_secs(60);
        while !hw::client::Client::adapter_running()? {
            if Instant::now() > deadline {
                return Err("the new clutch-hw publishes no states after 60 s".into());
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        if self.serve.is_none() {
            self.serve = Some(self.start_serve()?);
        }
        Ok(())
    }

    fn start_serve(&self) -> Result<Serve, CliError> {
        let log = std::fs::File::create(self.dir.join("serve.log"))?;
        let child = Command::new(std::env::current_exe()?)
            .args(["--cell", &path_arg(&self.cell_file)?, "serve", "--connect"])
            .args(["--pictures", &path_arg(&self.dir.join("pictures"))?])
            .args(["--max-picks", &(2 * self.args.objects).to_string()])
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()?;
        Ok(Serve(child))
    }

    /// A connection to `clutch serve` once it answers (it loads its models first).
    fn operator(&mut self) -> Result<Operator, CliError> {
        let deadline = Instant::now() + Duration::from_secs(180);
        loop {
            let answered = Operator::connect().and_then(|o| {
                let s = o.ask(&OperatorRequest::new(OperatorAction::Status, &[])?)?;
                Ok((o, s.busy == 0))
            });
            match answered {
                Ok((o, true)) => return Ok(o),
                Ok((_, false)) | Err(_) if Instant::now() < deadline => {}
                Ok(_) => return Err("clutch serve stays busy before an order".into()),
                Err(e) => return Err(self.serve_failed(&e)),
            }
            if let Some(serve) = self.serve.as_mut()
                && let Ok(Some(status)) = serve.0.try_wait()
            {
                return Err(self.serve_failed(&format!("it exited ({status})")));
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    fn serve_failed(&self, why: &str) -> CliError {
        let log = std::fs::read_to_string(self.dir.join("serve.log")).unwrap_or_default();
        format!("clutch serve does not answer: {why}\n{log}").into()
    }

    fn serve_pid(&self) -> u32 {
        self.serve.as_ref().map_or(0, |s| s.0.id())
    }

    fn adapter_pid(&self) -> u32 {
        self.adapter.as_ref().map_or(0, AdapterProcess::pid)
    }

    /// Clears `scene` under `fault` (due `fault_at` s into the order), then looks.
    fn round(
        &mut self,
        operator: &Operator,
        scene: &Path,
        scene_seed: u64,
        fault: SoakFault,
        fault_at: f64,
    ) -> Result<Round, CliError> {
        let started = Instant::now();
        let due = started + Duration::from_secs_f64(fault_at);
        let limit = Duration::from_secs_f64(self.args.order_limit);
        let injector = match fault {
            SoakFault::Kill => Some(Injector::kill(self.adapter_pid(), due)),
            SoakFault::Abort => Some(Injector::abort(due)),
            _ => None,
        };
        let mut counts = Counts {
            signature: fault.signature(),
            ..Counts::default()
        };
        let clear = OperatorRequest::new(OperatorAction::Clear, &[])?;
        let outcome = operator.run(&clear, Some(limit), |p| counts.add(p));
        injector.map(Injector::join).transpose()?;
        let (outcome, hung) = match outcome {
            Ok(text) => (text, false),
            Err(e) => (format!("no outcome: {e}"), true),
        };
        if fault == SoakFault::Kill {
            // The killed adapter is replaced by a new one on the same scene.
            self.start_adapter(scene, None)?;
        }
        let look = if hung {
            Err("not asked: the order hung".to_string())
        } else {
            operator.ask(&OperatorRequest::new(OperatorAction::Look, &[])?)
        };
        let looked = Instant::now();
        let (look, ok) = match look {
            Ok(r) => (
                executive::operator::messages::read_text(&r.text),
                r.accepted == 1,
            ),
            Err(e) => (e, false),
        };
        let recovered = counts.effect.as_ref().and_then(|(hit, _)| {
            let back = counts.resumed.or(ok.then_some(looked))?;
            Some(back.saturating_duration_since(*hit).as_secs_f64())
        });
        Ok(Round {
            scene_seed,
            fault,
            fault_at_s: (fault != SoakFault::None).then_some(fault_at),
            fault_effect: counts.effect.map(|(_, text)| text),
            outcome,
            hung,
            picks: counts.picks,
            picked: counts.picked,
            faults_seen: counts.faults,
            recovered_s: recovered,
            look,
            seconds: started.elapsed().as_secs_f64(),
            serve_memory: resident(self.serve_pid()),
        })
    }
}

fn path_arg(p: &Path) -> Result<String, CliError> {
    Ok(p.to_str()
        .ok_or_else(|| format!("{} is not UTF-8", p.display()))?
        .to_string())
}
