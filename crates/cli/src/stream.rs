//! Where the viewer stream goes, decided before anything is sent: a file (`--save`), a viewer
//! at a URL (`--connect`, checked to answer), a viewer already listening on the default port,
//! a native viewer spawned when one is installed and a display exists, else (or with `--web`)
//! the bundled web viewer served on localhost (its URL printed, kept serving after the run
//! until SIGINT or SIGTERM; the exit code is then the run's).
//! A stream that would silently drop data is never opened.

use crate::args::RunArgs;
use crate::exit::{Failure, input};
use dnmm_scenario::{Built, Scenario};
use dnmm_viz::{DEFAULT_PORT, RerunSink, SceneInfo, answers, can_spawn_viewer, socket_of};
use std::net::SocketAddr;
use std::time::Duration;

/// An open viewer stream and where it goes.
pub struct Viewer {
    /// The sink the runner feeds.
    pub sink: RerunSink,
    /// Where the data goes, for the user.
    pub destination: String,
    /// The web viewer server, when the stream goes to it: it must outlive the run (Rerun does
    /// not export its type; dropping it stops the server).
    pub web: Option<Box<dyn std::any::Any + Send>>,
}

impl Viewer {
    /// After the run: a web viewer keeps serving until SIGINT or SIGTERM, so the user can
    /// still look; every other destination is complete once the stream is dropped.
    pub fn keep_serving(self) {
        if self.web.is_some() {
            println!(
                "the web viewer keeps serving at {} — press Ctrl-C to stop",
                self.destination
            );
            while crate::interrupt::received().is_none() {
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

fn scene_info(args: &RunArgs, scenario: &Scenario, built: &Built) -> SceneInfo {
    SceneInfo::of(scenario, built, args.log_every)
}

/// The viewer layout, its camera following the physical robot when there is one.
fn layout(rec: &rerun::RecordingStream, args: &RunArgs) -> Result<(), Failure> {
    dnmm_viz::send_layout(rec, args.followed_engine())
        .map_err(|e| input(anyhow::anyhow!("sending the viewer layout: {e}")))
}

/// Opens the stream the flags and the machine allow, or none.
pub fn open(
    args: &RunArgs,
    name: &str,
    scenario: &Scenario,
    built: &Built,
) -> Result<Option<Viewer>, Failure> {
    if args.headless {
        return Ok(None);
    }
    let builder = || rerun::RecordingStreamBuilder::new("dnmm").recording_name(name);
    if args.web {
        return serve_web(args, builder(), scenario, built);
    }
    let (rec, destination) = if let Some(path) = &args.save {
        let rec = builder()
            .save(path)
            .map_err(|e| input(anyhow::anyhow!("--save {}: {e}", path.display())))?;
        (rec, format!("recording {}", path.display()))
    } else if let Some(url) = &args.connect {
        let Some(addr) = socket_of(url) else {
            return Err(input(anyhow::anyhow!(
                "--connect {url}: not a host:port URL"
            )));
        };
        if !answers(&addr) {
            return Err(input(anyhow::anyhow!(
                "--connect {url}: no Rerun viewer answers at {addr}"
            )));
        }
        let rec = builder()
            .connect_grpc_opts(url.clone())
            .map_err(|e| input(anyhow::anyhow!("--connect {url}: {e}")))?;
        (rec, format!("the viewer at {url}"))
    } else if answers(&SocketAddr::from(([127, 0, 0, 1], DEFAULT_PORT))) {
        let rec = builder().connect_grpc().map_err(|e| {
            input(anyhow::anyhow!(
                "connecting to the viewer on port {DEFAULT_PORT}: {e}"
            ))
        })?;
        (rec, format!("the viewer listening on port {DEFAULT_PORT}"))
    } else if can_spawn_viewer() {
        let rec = builder()
            .spawn()
            .map_err(|e| input(anyhow::anyhow!("spawning the Rerun viewer: {e}")))?;
        (rec, "a new Rerun viewer window".to_owned())
    } else {
        return serve_web(args, builder(), scenario, built);
    };
    layout(&rec, args)?;
    if !args.quiet {
        println!("streaming to {destination}");
    }
    let sink = RerunSink::new(rec, scene_info(args, scenario, built));
    Ok(Some(Viewer {
        sink: if args.save.is_some() {
            sink
        } else {
            sink.live()
        },
        destination,
        web: None,
    }))
}

/// Serves the recording over gRPC on localhost and the bundled web viewer beside it.
fn serve_web(
    args: &RunArgs,
    builder: rerun::RecordingStreamBuilder,
    scenario: &Scenario,
    built: &Built,
) -> Result<Option<Viewer>, Failure> {
    let served = dnmm_viz::serve_web(builder, args.grpc_port, args.web_port).map_err(|e| {
        input(anyhow::anyhow!(
            "--grpc-port {} / --web-port {}: {e}",
            args.grpc_port,
            args.web_port
        ))
    })?;
    layout(&served.rec, args)?;
    // The URL goes to stdout even with --quiet: without it the stream is useless.
    println!(
        "no native viewer here: open {} in a browser (web viewer on localhost)",
        served.url
    );
    Ok(Some(Viewer {
        sink: RerunSink::new(served.rec, scene_info(args, scenario, built)).live(),
        destination: served.url,
        web: Some(served.server),
    }))
}
