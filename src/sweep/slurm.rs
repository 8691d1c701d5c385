//! The Slurm path of a sweep (`sweep SWEEP.toml --out DIR --scheduler slurm`): the
//! unfinished points' folders are written as the local pool writes them, then one job
//! array runs them, task k running the k-th of them with this same binary
//! (`sediment-mps sweep run-point DIR N`, which is [`super::run_point`], the local pool's
//! own function). The batch script is `DIR/sweep.sbatch`, the tasks' logs
//! `DIR/slurm/JOB_TASK.out`, and `DIR/slurm-jobs.txt` lists each submission's job id and
//! points. [`wait`] polls `squeue` until the array is gone.

use super::{load, point_dir, write_point};
use anyhow::{Context, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How to submit.
#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    /// At most this many tasks of the array at once (`--array=…%N`).
    pub max_running: Option<usize>,
    /// More options for `sbatch` (a partition, a time limit, an account), after this
    /// module's own so that they override them.
    pub sbatch_args: Vec<String>,
}

/// What [`submit`] did.
#[derive(Clone, Debug, PartialEq)]
pub enum Submission {
    /// Every point had finished before: nothing was submitted (the table is rewritten).
    NothingToDo { points: usize },
    /// One job array, task k running `points[k]`.
    Submitted { job: String, points: Vec<usize> },
}

/// A path for a POSIX shell, in single quotes.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Runs a Slurm command and returns its stdout; an error names the command and gives its
/// stderr.
fn slurm(program: &str, args: &[String]) -> anyhow::Result<String> {
    let line = std::iter::once(program.to_string())
        .chain(args.iter().cloned())
        .collect::<Vec<_>>()
        .join(" ");
    let out = Command::new(program).args(args).output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            anyhow::anyhow!(
                "cannot run `{line}`: `{program}` is not on PATH (is this a Slurm login node, \
                 with the Slurm client commands installed?)"
            )
        } else {
            anyhow::anyhow!("cannot run `{line}`: {e}")
        }
    })?;
    if !out.status.success() {
        bail!(
            "`{line}` failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Writes every unfinished point's folder and submits them as one job array. Running it
/// again submits only what has not completed, so a sweep resumes.
pub fn submit(sweep: &Path, out: &Path, opts: &SlurmOptions) -> anyhow::Result<Submission> {
    let (points, until) = load(sweep)?;
    crate::output::prepare_output_dir(out)?;
    // The tasks run elsewhere and in another folder: absolute paths only.
    let out =
        std::fs::canonicalize(out).with_context(|| format!("cannot resolve {}", out.display()))?;
    let mut todo = Vec::new();
    for p in &points {
        let dir = point_dir(&out, p.id);
        if !crate::ensemble::finished(&dir) {
            write_point(&dir, p, until)?;
            todo.push(p.id);
        }
    }
    if todo.is_empty() {
        super::collect(&out)?;
        return Ok(Submission::NothingToDo {
            points: points.len(),
        });
    }
    let exe = std::env::current_exe().context("cannot find this program's own path")?;
    let script = write_script(&out, &exe, &todo)?;
    let logs = out.join("slurm");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    let mut array = format!("--array=0-{}", todo.len() - 1);
    if let Some(n) = opts.max_running {
        array.push_str(&format!("%{}", n.max(1)));
    }
    let mut args = vec![
        "--parsable".to_string(),
        array,
        "--job-name=sediment-sweep".into(),
        "--ntasks=1".into(),
        "--cpus-per-task=1".into(),
        format!("--chdir={}", out.display()),
        format!("--output={}", logs.join("%A_%a.out").display()),
    ];
    args.extend(opts.sbatch_args.iter().cloned());
    args.push(script.display().to_string());
    let stdout = slurm("sbatch", &args)?;
    // `--parsable` prints `JOBID` or `JOBID;CLUSTER`.
    let job = stdout.trim().split(';').next().unwrap_or("").to_string();
    if job.is_empty() || !job.bytes().all(|b| b.is_ascii_digit()) {
        bail!("sbatch printed no job id: {:?}", stdout.trim());
    }
    let record = out.join("slurm-jobs.txt");
    let ids: Vec<String> = todo.iter().map(usize::to_string).collect();
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&record)
        .and_then(|mut f| writeln!(f, "job {job}: points {}", ids.join(",")))
        .with_context(|| format!("cannot write {}", record.display()))?;
    Ok(Submission::Submitted { job, points: todo })
}

/// `DIR/sweep.sbatch`: task k of the array runs the k-th unfinished point.
fn write_script(out: &Path, exe: &Path, todo: &[usize]) -> anyhow::Result<PathBuf> {
    let ids: Vec<String> = todo.iter().map(usize::to_string).collect();
    let text = format!(
        "#!/bin/sh\n\
         # Written by `sediment-mps sweep --scheduler slurm`: one task of a job array per\n\
         # point not finished at submission; task k runs the k-th of them, in its folder\n\
         # {dir}/point-NNN/, as the local pool runs it.\n\
         set -eu\n\
         set -- {ids}\n\
         shift \"$SLURM_ARRAY_TASK_ID\"\n\
         exec {exe} sweep run-point {dirq} \"$1\"\n",
        dir = out.display(),
        ids = ids.join(" "),
        exe = quote(&exe.display().to_string()),
        dirq = quote(&out.display().to_string()),
    );
    let path = out.join("sweep.sbatch");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The state of each of a job's tasks that `squeue` still lists (`-r`: one line per
/// task, pending ones too); empty once the job has left the queue.
pub fn queued(job: &str) -> anyhow::Result<Vec<String>> {
    let args: Vec<String> = ["-h", "-r", "-j", job, "-o", "%T"].map(String::from).into();
    match slurm("squeue", &args) {
        Ok(text) => Ok(text.lines().map(|l| l.trim().to_string()).collect()),
        // A job that ended long enough ago is forgotten: gone from the queue as well.
        Err(e) if format!("{e}").contains("Invalid job id") => Ok(Vec::new()),
        Err(e) => Err(e),
    }
}

/// Each task's final state from `scontrol show job -o` (`ArrayTaskId`, `JobState`), for
/// as long as the controller remembers the job (MinJobAge); empty after that.
pub fn final_states(job: &str) -> Vec<(String, String)> {
    let Ok(text) = slurm(
        "scontrol",
        &["show".into(), "job".into(), "-o".into(), job.into()],
    ) else {
        return Vec::new();
    };
    let field = |line: &str, key: &str| {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(key))
            .unwrap_or("?")
            .to_string()
    };
    let mut states: Vec<(String, String)> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| (field(l, "ArrayTaskId="), field(l, "JobState=")))
        .collect();
    states.sort_by_key(|(t, _)| t.parse::<u64>().unwrap_or(u64::MAX));
    states
}

/// Polls `squeue` every `poll` until the job has left the queue, printing its task
/// states when they change (with `progress`). `stop` ends the wait early (the job runs
/// on) with an error saying so.
pub fn wait(
    job: &str,
    poll: Duration,
    progress: bool,
    stop: Option<&AtomicBool>,
) -> anyhow::Result<()> {
    let mut last = String::new();
    loop {
        let states = queued(job)?;
        if states.is_empty() {
            return Ok(());
        }
        if progress {
            let mut counts = std::collections::BTreeMap::new();
            for s in &states {
                *counts.entry(s.as_str()).or_insert(0) += 1;
            }
            let now = counts
                .iter()
                .map(|(s, n)| format!("{n} {}", s.to_lowercase()))
                .collect::<Vec<_>>()
                .join(", ");
            if now != last {
                eprintln!("job {job}: {now}");
                last = now;
            }
        }
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            bail!("stopped waiting; job {job} runs on (`sweep collect DIR` once it has ended)");
        }
        std::thread::sleep(poll);
    }
}

/// `sweep SWEEP.toml --scheduler slurm`: submits the points not finished yet as one job
/// array; with `wait`, waits for it (`stop` cancels it), collects the table and fails
/// naming every point that did not finish, with the tasks' states.
pub fn run(
    file: &Path,
    out: &Path,
    opts: &SlurmOptions,
    wait_for_it: bool,
    progress: bool,
    stop: Option<&AtomicBool>,
) -> anyhow::Result<()> {
    use crate::status::Status;
    let (job, points) = match submit(file, out, opts)? {
        Submission::NothingToDo { points } => {
            eprintln!(
                "all {points} points have finished; table in {}",
                out.join("sweep.csv").display()
            );
            return Ok(());
        }
        Submission::Submitted { job, points } => (job, points),
    };
    eprintln!(
        "submitted {} points as the Slurm job array {job} (script {}, logs in {})",
        points.len(),
        out.join("sweep.sbatch").display(),
        out.join("slurm").display()
    );
    println!("{job}");
    if !wait_for_it {
        eprintln!(
            "when it has ended: sediment-mps sweep collect {}",
            out.display()
        );
        return Ok(());
    }
    wait(&job, Duration::from_secs(1), progress, stop)?;
    let table = super::collect(out)?;
    let failed: Vec<String> = points
        .iter()
        .map(|&id| (id, super::point_status(&point_dir(out, id))))
        .filter(|(_, s)| s.as_ref().is_none_or(|r| r.status != Status::Completed))
        .map(|(id, s)| {
            let s = s.map_or("not finished".into(), |r| r.to_string());
            format!("point {id}: {s}")
        })
        .collect();
    let states = final_states(&job);
    eprintln!("job {job} ended; table in {}", table.display());
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {} points did not finish (run again to resume; task logs in {}){}:\n{}",
        failed.len(),
        points.len(),
        out.join("slurm").display(),
        if states.is_empty() {
            String::new()
        } else {
            format!(
                "; task states: {}",
                states
                    .iter()
                    .map(|(t, s)| format!("{t} {s}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        failed.join("\n")
    );
    Ok(())
}
