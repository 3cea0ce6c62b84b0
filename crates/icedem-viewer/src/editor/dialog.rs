//! The platform's file dialogs (the `rfd` crate: a desktop portal or zenity on Linux, the
//! system's own elsewhere), run in the background so the window keeps drawing. Where none
//! can open (no display, no portal and no zenity) the editor says so; the typed path beside
//! each button stays the way in.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A dialog that answers "nothing" sooner than this never opened: a person takes longer to
/// cancel one. rfd reports a missing portal or zenity only in its log, as a cancel.
const NEVER_OPENED: Duration = Duration::from_millis(300);

/// What a dialog is for: the field its answer goes into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// The scenario file to open.
    OpenScenario,
    /// The file to save the scenario as.
    SaveScenario,
    /// The folder a run writes into.
    RunFolder,
    /// A results folder to open in the Results tab.
    OpenResults,
}

/// How a dialog ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The user chose this path.
    Chosen(PathBuf),
    /// The user closed the dialog.
    Cancelled,
    /// No dialog could open; the sentence says why and what to do instead.
    Unavailable(String),
}

/// A dialog open in the background.
pub struct Dialog {
    /// What the answer is for.
    pub purpose: Purpose,
    started: Instant,
    answer: mpsc::Receiver<Option<PathBuf>>,
}

/// The sentence shown where no dialog can open.
pub const UNAVAILABLE: &str = "no file dialog can open here (it needs a display and a desktop \
     portal or zenity): type the path in the box instead";

/// Why no dialog can open on this machine, where that is known before trying: a Unix
/// session without a display (a server, a test). `None`: try one.
pub fn known_unavailable() -> Option<String> {
    let unix_desktop = cfg!(all(unix, not(target_os = "macos")));
    let display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|d| !d.is_empty()));
    (unix_desktop && !display).then(|| UNAVAILABLE.to_string())
}

/// Opens the dialog for `purpose`, starting in `start` (a file or folder the field names now,
/// where there is one); refused with the reason where none can open.
pub fn open(purpose: Purpose, start: Option<PathBuf>) -> Result<Dialog, String> {
    if let Some(why) = known_unavailable() {
        return Err(why);
    }
    let mut d = rfd::AsyncFileDialog::new();
    let start_dir = start.as_ref().and_then(|p| {
        if p.is_dir() {
            Some(p.clone())
        } else {
            p.parent()
                .filter(|d| d.is_dir() && !d.as_os_str().is_empty())
                .map(PathBuf::from)
        }
    });
    if let Some(dir) = start_dir {
        d = d.set_directory(dir);
    }
    let toml = |d: rfd::AsyncFileDialog| d.add_filter("IceDEM scenario (TOML)", &["toml"]);
    // The future is made here (on macOS the dialog must start on the window's thread) and
    // awaited on another thread.
    let answer = match purpose {
        Purpose::OpenScenario => Box::pin(toml(d).set_title("Open a scenario").pick_file())
            as std::pin::Pin<Box<dyn std::future::Future<Output = _> + Send>>,
        Purpose::SaveScenario => {
            let name = start
                .as_ref()
                .and_then(|p| p.file_name())
                .map_or("scenario.toml".into(), |n| n.to_string_lossy().into_owned());
            Box::pin(
                toml(d)
                    .set_title("Save the scenario as")
                    .set_file_name(name)
                    .save_file(),
            )
        }
        Purpose::RunFolder => Box::pin(
            d.set_title("The folder the run writes into")
                .set_can_create_directories(true)
                .pick_folder(),
        ),
        Purpose::OpenResults => Box::pin(d.set_title("Open a results folder").pick_folder()),
    };
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let chosen = pollster::block_on(answer).map(|h| h.path().to_path_buf());
        let _ = tx.send(chosen);
    });
    Ok(Dialog {
        purpose,
        started: Instant::now(),
        answer: rx,
    })
}

impl Dialog {
    /// The dialog's ending, once it has one.
    pub fn poll(&self) -> Option<Outcome> {
        match self.answer.try_recv() {
            Ok(r) => Some(outcome(r, self.started.elapsed())),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(Outcome::Unavailable(UNAVAILABLE.into())),
        }
    }
}

/// The ending of a dialog that answered `chosen` after `elapsed`.
pub fn outcome(chosen: Option<PathBuf>, elapsed: Duration) -> Outcome {
    match chosen {
        Some(p) => Outcome::Chosen(p),
        None if elapsed < NEVER_OPENED => Outcome::Unavailable(UNAVAILABLE.into()),
        None => Outcome::Cancelled,
    }
}

#[cfg(test)]
mod tests {
    // Rule: a dialog that could not open is told apart from one the user cancelled.
    use super::*;

    #[test]
    fn a_dialog_that_never_opened_is_named() {
        let p = PathBuf::from("/tmp/x.toml");
        assert_eq!(
            outcome(Some(p.clone()), Duration::from_millis(5)),
            Outcome::Chosen(p)
        );
        assert!(matches!(
            outcome(None, Duration::from_millis(5)),
            Outcome::Unavailable(_)
        ));
        assert_eq!(outcome(None, Duration::from_secs(3)), Outcome::Cancelled);
    }
}
