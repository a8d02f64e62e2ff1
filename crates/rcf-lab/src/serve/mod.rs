//! `rcf serve`: the closed loop in real time with the 3D view in a browser.
//!
//! The simulation runs on its own thread ([`sim::LiveSim`], paced by the wall clock); it takes
//! the page's requests between steps from a channel it never waits on, and publishes a sample
//! every 20 ms into a `watch` channel that keeps only the latest one. Each page is served by its
//! own task, which sends the latest sample when it can: a slow or closed page makes that task
//! skip samples or end, and never holds up the simulation.
//!
//! Routes: `GET /` the page ([`crate::view::page::live_html`]), `GET /ws` the WebSocket
//! ([`protocol`]), `GET /favicon.ico` no content (so that the browser logs no 404).

pub mod protocol;
pub mod sim;

use anyhow::{Context, Result};
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use protocol::{Reply, Request, Settings};
use sim::{LiveSim, PUBLISH_INTERVAL};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{broadcast, oneshot, watch};

/// Largest message the page may send \[bytes\].
const MAX_MESSAGE: usize = 64 * 1024;
/// How long a page waits for the simulation to answer a request.
const ANSWER_TIMEOUT: Duration = Duration::from_secs(2);
/// The simulation may fall this far behind the wall clock before it drops time \[s\].
const MAX_LAG: f64 = 0.1;

/// A request with the channel for its answer.
type Ask = (Request, oneshot::Sender<Reply>);

/// What every page's task shares.
#[derive(Clone)]
struct App {
    page: Arc<String>,
    scene: Arc<serde_json::Value>,
    settings: Arc<Mutex<Settings>>,
    requests: mpsc::Sender<Ask>,
    samples: watch::Receiver<Arc<Vec<u8>>>,
    notes: broadcast::Sender<String>,
}

/// A running server; dropping it stops the simulation thread (the HTTP task ends with the
/// runtime).
pub struct Server {
    /// The address it listens on.
    pub addr: SocketAddr,
    stop: Arc<AtomicBool>,
    sim: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.sim.take() {
            if h.join().is_err() {
                eprintln!("rcf serve: the simulation thread panicked");
            }
        }
    }
}

/// Starts the simulation thread (HyQ) and the HTTP server on `addr` (port 0: any free port)
/// inside the current tokio runtime.
pub async fn start(addr: SocketAddr) -> Result<Server> {
    start_with(addr, LiveSim::new()?).await
}

/// [`start`] with the live simulation `sim` (e.g. [`LiveSim::for_robot`]).
pub async fn start_with(addr: SocketAddr, sim: LiveSim) -> Result<Server> {
    let scene = serde_json::to_value(sim.scene()).context("serialising the scene")?;
    let settings = Arc::new(Mutex::new(sim.settings()));
    let (requests, asks) = mpsc::channel::<Ask>();
    let (publish, samples) = watch::channel(Arc::new(Vec::new()));
    let (notes, _) = broadcast::channel(16);
    let stop = Arc::new(AtomicBool::new(false));
    let thread = {
        let (settings, notes, stop) = (settings.clone(), notes.clone(), stop.clone());
        std::thread::Builder::new()
            .name("rcf-live-sim".into())
            .spawn(move || run_simulation(sim, asks, publish, settings, notes, stop))
            .context("starting the simulation thread")?
    };
    let app = App {
        page: Arc::new(crate::view::page::live_html()),
        scene: Arc::new(scene),
        settings,
        requests,
        samples,
        notes,
    };
    let router = Router::new()
        .route("/", get(index))
        .route("/ws", get(websocket))
        .route("/favicon.ico", get(|| async { axum::http::StatusCode::NO_CONTENT }))
        .with_state(app);
    let listener = tokio::net::TcpListener::bind(addr).await.with_context(|| format!("listening on {addr}"))?;
    let addr = listener.local_addr().context("reading the bound address")?;
    tokio::spawn(async move {
        if let Err(e) = axum::serve(listener, router).await {
            eprintln!("rcf serve: the HTTP server stopped: {e}");
        }
    });
    Ok(Server { addr, stop, sim: Some(thread) })
}

/// `rcf serve`: `robot` live on `addr` until the process is stopped (Ctrl-C).
pub fn serve(addr: SocketAddr, robot: crate::robot::Robot) -> Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async {
        let server = start_with(addr, LiveSim::for_robot(robot)?).await?;
        println!("rcf serve: open http://{} in a browser (Ctrl-C to stop)", server.addr);
        std::future::pending::<()>().await;
        Ok(())
    })
}

/// The simulation thread: real-time pacing, requests between steps, a sample every 20 ms.
fn run_simulation(
    mut sim: LiveSim,
    asks: mpsc::Receiver<Ask>,
    publish: watch::Sender<Arc<Vec<u8>>>,
    settings: Arc<Mutex<Settings>>,
    notes: broadcast::Sender<String>,
    stop: Arc<AtomicBool>,
) {
    let period = Duration::from_secs_f64(PUBLISH_INTERVAL);
    let (mut wall0, mut sim0) = (Instant::now(), sim.time());
    let mut next = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        while let Ok((request, answer)) = asks.try_recv() {
            let reply = sim.handle(&request);
            if matches!(request, Request::Reset {}) {
                (wall0, sim0) = (Instant::now(), sim.time());
            }
            if let Ok(mut s) = settings.lock() {
                *s = sim.settings();
            }
            // The page may have gone before the answer: then there is no one to tell.
            answer.send(reply).ok();
        }
        let target = sim0 + wall0.elapsed().as_secs_f64();
        if target - sim.time() > MAX_LAG {
            (wall0, sim0) = (Instant::now(), sim.time());
        }
        if let Err(message) = sim.advance_to(target.min(sim.time() + MAX_LAG)) {
            (wall0, sim0) = (Instant::now(), sim.time());
            notes.send(message).ok(); // no page connected: no one to tell
        }
        match sim.sample_bytes() {
            Ok(bytes) => {
                publish.send_replace(Arc::new(bytes));
            }
            Err(e) => {
                notes.send(format!("computing the sample failed: {e:#}")).ok();
            }
        }
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else {
            next = now;
        }
    }
}

async fn index(State(app): State<App>) -> Html<String> {
    Html(app.page.as_ref().clone())
}

async fn websocket(ws: WebSocketUpgrade, State(app): State<App>) -> Response {
    ws.max_message_size(MAX_MESSAGE).on_upgrade(move |socket| session(socket, app)).into_response()
}

/// One page: the scene first, then samples as they come, and an answer to every message.
async fn session(mut socket: WebSocket, app: App) {
    let settings = match app.settings.lock() {
        Ok(s) => *s,
        Err(_) => return,
    };
    let hello = Reply::Scene { scene: app.scene.as_ref().clone(), settings };
    if socket.send(Message::Text(hello.to_json())).await.is_err() {
        return;
    }
    let mut samples = app.samples.clone();
    let mut notes = app.notes.subscribe();
    loop {
        let out = tokio::select! {
            changed = samples.changed() => match changed {
                Ok(()) => Message::Binary(samples.borrow_and_update().as_ref().clone()),
                Err(_) => break,
            },
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Text(text))) => Message::Text(answer(&app, &text).await.to_json()),
                Some(Ok(Message::Binary(_))) => Message::Text(
                    Reply::Error { message: "bad message: expected JSON text, found a binary message".into() }.to_json(),
                ),
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                Some(Ok(_)) => continue,
            },
            note = notes.recv() => match note {
                Ok(message) => Message::Text(Reply::Error { message }.to_json()),
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => break,
            },
        };
        if socket.send(out).await.is_err() {
            break;
        }
    }
}

/// The answer to the page's message `text`: an error for a bad one (nothing changes), else the
/// simulation's answer.
async fn answer(app: &App, text: &str) -> Reply {
    let request = match Request::parse(text) {
        Ok(r) => r,
        Err(message) => return Reply::Error { message },
    };
    let (tx, rx) = oneshot::channel();
    if app.requests.send((request, tx)).is_err() {
        return Reply::Error { message: "the simulation has stopped".into() };
    }
    match tokio::time::timeout(ANSWER_TIMEOUT, rx).await {
        Ok(Ok(reply)) => reply,
        _ => Reply::Error { message: "the simulation did not answer in time".into() },
    }
}
