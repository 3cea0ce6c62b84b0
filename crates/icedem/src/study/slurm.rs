//! The Slurm executor's files and the scheduler's answers: `study.sbatch`, a job array with
//! one task per point, each task an ordinary `icedem run` of its point (or `icedem run
//! --resume` of it when its folder holds a checkpoint, so a requeued or resubmitted array
//! continues where it stopped, and a finished point is left alone); `sbatch --parsable`'s job
//! id; `squeue` and `sacct` lines. Slurm is the interface (DESIGN.md): no scheduler of ours.

use std::path::Path;

/// What `--executor slurm` asks of the scheduler.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    /// `--partition` (default: the cluster's).
    pub partition: Option<String>,
    /// `--time`, the limit of each task (Slurm's formats: `30`, `2:00:00`, `1-00:00:00`).
    pub time: Option<String>,
    /// `--cpus-per-task`, also each run's `--threads` [-].
    pub cpus_per_task: usize,
    /// The job's name.
    pub job_name: String,
}

/// `s` quoted for bash (single quotes; a single quote inside closed, escaped and reopened).
pub fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The job array's script for the study in `dir` (absolute), whose points are `ids`, run by
/// the icedem binary `exe` (absolute).
pub fn script(dir: &Path, exe: &Path, ids: &[String], opts: &SlurmOptions) -> String {
    let q = |p: &Path| quote(&p.display().to_string());
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(
        "# IceDEM study: one array task per point, each an ordinary `icedem run` of the point's\n",
    );
    s.push_str(
        "# scenario into runs/<id>/ (written by `icedem study run --executor slurm`; resubmit it\n",
    );
    s.push_str(
        "# with `sbatch` to continue: finished points are skipped, stopped ones resumed).\n",
    );
    s.push_str(&format!(
        "#SBATCH --job-name={}\n",
        opts.job_name.replace(char::is_whitespace, "_")
    ));
    s.push_str(&format!(
        "#SBATCH --array=0-{}\n",
        ids.len().saturating_sub(1)
    ));
    s.push_str(&format!(
        "#SBATCH --cpus-per-task={}\n",
        opts.cpus_per_task.max(1)
    ));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!(
        "#SBATCH --output={}/logs/slurm-%A_%a.out\n",
        dir.display()
    ));
    if let Some(p) = &opts.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &opts.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    s.push_str("set -u\n");
    s.push_str(&format!("study={}\n", q(dir)));
    s.push_str(&format!("icedem={}\n", q(exe)));
    s.push_str(&format!("ids=({})\n", ids.join(" ")));
    s.push_str(&format!(
        r#"id="${{ids[$SLURM_ARRAY_TASK_ID]}}"
run="$study/runs/$id"
log="$study/logs/$id.log"
threads="${{SLURM_CPUS_PER_TASK:-{cpus}}}"
mkdir -p "$study/logs" "$study/runs"
if grep -qs '"status": "finished"' "$run/summary.json"; then
  echo "point $id: already finished" >>"$log"
  exit 0
fi
rm -f "$study/logs/$id.error"
echo "point $id: task $SLURM_ARRAY_JOB_ID"_"$SLURM_ARRAY_TASK_ID on $(hostname)" >>"$log"
if [ -f "$run/checkpoint.bin" ]; then
  "$icedem" run --resume "$run" --threads "$threads" --progress plain >>"$log" 2>&1
else
  "$icedem" run "$study/points/$id.toml" -o "$run" --overwrite --threads "$threads" --progress plain >>"$log" 2>&1
fi
rc=$?
# A run that ended in an error before writing a failed summary leaves its diagnosis here.
if [ "$rc" -ne 0 ] && [ "$rc" -ne 130 ] && ! grep -qs '"status": "failed"' "$run/summary.json"; then
  {{ echo "icedem run exited with status $rc:"; grep -A12 -m1 '^error' "$log" || tail -n 5 "$log"; }} >"$study/logs/$id.error"
fi
exit "$rc"
"#,
        cpus = opts.cpus_per_task.max(1)
    ));
    s
}

/// The job id of `sbatch --parsable`'s answer (`123` or `123;cluster`).
pub fn job_id(stdout: &str) -> Option<String> {
    let id = stdout.trim().split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

/// Array task index and state from lines of `squeue -h -r -o "%K %T"` or
/// `sacct -n -P -X -o JobID,State` (`123_4|COMPLETED`); other lines are skipped.
pub fn task_states(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .filter_map(|l| {
            let mut parts = l.split(['|', ' ']).filter(|p| !p.is_empty());
            let id = parts.next()?;
            let state = parts.next()?.to_string();
            let index = id.rsplit('_').next()?;
            Some((index.parse().ok()?, state))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule: the script is one array task per point and resumes a stopped point; sbatch's and
    // squeue's answers are read as the commands print them.
    use super::*;

    #[test]
    fn script_and_answers() {
        let ids = vec!["0000".to_string(), "0001".to_string()];
        let opts = SlurmOptions {
            partition: Some("debug".into()),
            time: Some("10:00".into()),
            cpus_per_task: 2,
            job_name: "my study".into(),
        };
        let s = script(
            Path::new("/tmp/st ud'y"),
            Path::new("/bin/icedem"),
            &ids,
            &opts,
        );
        assert!(s.contains("#SBATCH --array=0-1\n"));
        assert!(s.contains("#SBATCH --partition=debug\n#SBATCH --time=10:00\n"));
        assert!(s.contains("study='/tmp/st ud'\\''y'\n"));
        assert!(s.contains("ids=(0000 0001)"));
        assert!(s.contains("run --resume \"$run\""));
        assert_eq!(job_id("4711\n"), Some("4711".into()));
        assert_eq!(job_id("12;cluster"), Some("12".into()));
        assert_eq!(job_id("Submitted"), None);
        assert_eq!(
            task_states("1 RUNNING\n0 PENDING\n12_3|COMPLETED|0:0\nJobID\n"),
            vec![
                (1, "RUNNING".into()),
                (0, "PENDING".into()),
                (3, "COMPLETED".into())
            ]
        );
    }
}
