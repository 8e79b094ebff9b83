//! Accepting connections and serving HTTP/1 on them, with the bounds a
//! client cannot stretch:
//!
//! - at most `--max-connections` open at once (WebSocket sessions
//!   included). At the cap the connection that has been quiet longest
//!   (no request in flight, none begun) is closed to make room; when every
//!   connection is busy a new one gets 503 `too-many-connections` and is
//!   closed. Running out of file descriptors is handled the same way;
//! - a request's headers must arrive within `--header-read-timeout-ms` of
//!   their first byte (or of the connection opening), else the connection
//!   is closed;
//! - a kept-alive connection quiet for `--keep-alive-timeout-ms` is closed;
//! - a client that accepts none of our bytes for `--write-timeout-ms` is
//!   disconnected (a response or a session frame it does not read).
//!
//! Long because the accept loop, each connection's task and clock, and
//! the socket wrapper that keeps the clock are one mechanism around one
//! shared `Conn`.

use std::collections::HashMap;
use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::Body;
use axum::Router;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::io::{AsyncRead, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{watch, Notify, Semaphore};
use tokio::time::{Instant, Sleep};
use tower::ServiceExt;

use super::observe::{Metrics, Shed};
use super::AppState;

/// The connection bounds (see the module documentation).
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub max_connections: usize,
    pub header_read_timeout: Duration,
    pub keep_alive_timeout: Duration,
    pub write_timeout: Duration,
}

/// The problem document for a connection past the cap when none can be
/// closed for it.
const REFUSAL_BODY: &str = "{\"type\":\"about:blank#too-many-connections\",\
\"title\":\"Too many connections\",\"status\":503,\
\"detail\":\"every connection is busy; try again shortly\"}";

/// Refusals being written at once; past it a connection is just closed.
const MAX_REFUSALS: usize = 64;
/// How long a refusal may take to write.
const REFUSAL_TIMEOUT: Duration = Duration::from_secs(1);

/// Where one connection is in its exchange of requests.
#[derive(Debug)]
struct Clock {
    /// Requests being answered.
    in_flight: usize,
    /// When the connection last went quiet: opened, or answered a request.
    quiet_since: Instant,
    /// When the headers being read began (their first byte, or the
    /// connection opening for its first request).
    head_since: Option<Instant>,
    /// Whether any byte of the next request has arrived.
    head_bytes: bool,
}

/// What the connection's task is told or decides.
#[derive(Debug, PartialEq, Eq)]
enum Expiry {
    /// Headers too slow: close now.
    Header,
    /// Quiet too long: close once idle (at once, since nothing is in flight).
    KeepAlive,
}

/// One HTTP connection, shared by its task, its IO and its requests.
#[derive(Debug)]
struct Conn {
    clock: Mutex<Clock>,
    /// Wakes the task: asked to close (`evict`), or its clock changed.
    wake: Notify,
    evicted: AtomicBool,
    /// The HTTP exchange is over (the socket is a WebSocket's now, or
    /// closing): reads no longer move the clock.
    http_done: AtomicBool,
}

impl Conn {
    fn new(now: Instant) -> Self {
        Self {
            clock: Mutex::new(Clock {
                in_flight: 0,
                quiet_since: now,
                head_since: Some(now),
                head_bytes: false,
            }),
            wake: Notify::new(),
            evicted: false.into(),
            http_done: false.into(),
        }
    }

    fn clock(&self) -> std::sync::MutexGuard<'_, Clock> {
        self.clock.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Bytes arrived: the first of a request starts its header clock.
    fn received(&self) {
        if self.http_done.load(Ordering::Relaxed) {
            return;
        }
        let mut clock = self.clock();
        if clock.in_flight == 0 && !clock.head_bytes {
            clock.head_bytes = true;
            if clock.head_since.is_none() {
                clock.head_since = Some(Instant::now());
                drop(clock);
                self.wake.notify_one();
            }
        }
    }

    fn begin(&self) {
        let mut clock = self.clock();
        clock.in_flight += 1;
        clock.head_since = None;
        clock.head_bytes = false;
    }

    fn end(&self) {
        let mut clock = self.clock();
        clock.in_flight -= 1;
        clock.quiet_since = Instant::now();
    }

    /// When the connection has been quiet since, if nothing is in flight
    /// or begun: it may be closed to make room.
    fn quiet_since(&self) -> Option<Instant> {
        let clock = self.clock();
        (clock.in_flight == 0 && !clock.head_bytes).then_some(clock.quiet_since)
    }

    /// The next moment a timeout may fire, and what fires then.
    fn next_expiry(&self, limits: &Limits) -> (Instant, Option<Expiry>) {
        let clock = self.clock();
        if clock.in_flight > 0 {
            // Checked again later: the request's end moves the clock.
            let recheck = limits.header_read_timeout.min(limits.keep_alive_timeout);
            return (Instant::now() + recheck, None);
        }
        match clock.head_since {
            Some(since) => (since + limits.header_read_timeout, Some(Expiry::Header)),
            None => (
                clock.quiet_since + limits.keep_alive_timeout,
                Some(Expiry::KeepAlive),
            ),
        }
    }

    fn evict(&self) {
        self.evicted.store(true, Ordering::Relaxed);
        self.wake.notify_one();
    }
}

/// A request in flight on its connection, until answered or dropped.
struct InFlight(Arc<Conn>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.end();
    }
}

/// The open connections: counted until their socket closes (a WebSocket
/// session's too), listed while they serve HTTP (those may be closed to
/// make room).
#[derive(Debug)]
struct Registry {
    open: Arc<AtomicUsize>,
    next_id: AtomicU64,
    http: Mutex<HashMap<u64, Arc<Conn>>>,
}

impl Registry {
    fn http(&self) -> std::sync::MutexGuard<'_, HashMap<u64, Arc<Conn>>> {
        self.http.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Asks the `n` connections quiet the longest to close; returns how many
    /// were asked.
    fn evict_quietest(&self, n: usize) -> usize {
        let http = self.http();
        let mut quiet: Vec<(Instant, &Arc<Conn>)> = http
            .values()
            .filter(|c| !c.evicted.load(Ordering::Relaxed))
            .filter_map(|c| c.quiet_since().map(|t| (t, c)))
            .collect();
        let n = n.min(quiet.len());
        if n > 0 {
            quiet.select_nth_unstable_by_key(n - 1, |(t, _)| *t);
        }
        for (_, conn) in &quiet[..n] {
            conn.evict();
        }
        n
    }
}

/// Removes a connection from the count when its socket closes.
#[derive(Debug)]
struct Counted(Arc<Registry>);

impl Drop for Counted {
    fn drop(&mut self) {
        self.0.open.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The socket, with the header clock fed by reads and a write timeout.
struct Io {
    stream: TcpStream,
    conn: Arc<Conn>,
    write_timeout: Duration,
    /// Running while a write makes no progress.
    stall: Option<Pin<Box<Sleep>>>,
    /// hyper's own refusal of a request it cannot parse, being written as a
    /// problem document instead: the bytes and how many are sent.
    rewrite: Option<(Vec<u8>, usize)>,
    _counted: Counted,
}

/// hyper's own answer to a request it cannot parse (a request line over
/// 65 534 bytes, headers over its buffer, not HTTP): a bare 4xx head with
/// no body and no content type, after which it closes the connection.
/// Every answer of the router has a content type.
fn hyper_refusal(head: &[u8]) -> Option<u16> {
    if !head.starts_with(b"HTTP/1.1 4") {
        return None;
    }
    // hyper's refusals are a few short lines.
    let head = &head[..head.len().min(512)];
    let end = head.windows(4).position(|w| w == b"\r\n\r\n")?;
    let head = std::str::from_utf8(&head[..end]).ok()?.to_ascii_lowercase();
    let status: u16 = head.strip_prefix("http/1.1 4")?.get(..2)?.parse().ok()?;
    (head.contains("\r\ncontent-length: 0") && !head.contains("\r\ncontent-type:"))
        .then_some(400 + status)
}

/// hyper's refusal as every other error is: problem+json, with a request id.
fn refusal_problem(status: u16) -> Vec<u8> {
    let (kind, title, detail) = match status {
        414 => (
            "uri-too-long",
            "URI Too Long",
            "the request line is longer than the 65534 bytes the server reads; send what the \
             query carries in the request body",
        ),
        431 => (
            "headers-too-large",
            "Request Header Fields Too Large",
            "the request's headers are larger than the server reads",
        ),
        _ => (
            "bad-request",
            "Bad Request",
            "the request is not HTTP/1.1 the server can read",
        ),
    };
    let body = serde_json::json!({
        "type": format!("urn:auv-planner:problem:{kind}"),
        "title": title,
        "status": status,
        "detail": detail,
        "request_id": super::observe::new_id(),
    })
    .to_string();
    format!(
        "HTTP/1.1 {status} {title}\r\ncontent-type: {}\r\ncontent-length: {}\r\n\
         connection: close\r\n\r\n{body}",
        super::problem::PROBLEM_JSON,
        body.len()
    )
    .into_bytes()
}

impl Io {
    /// Writes the problem document in place of hyper's bare refusal (`len`:
    /// the bytes hyper handed over, reported written once it is sent).
    fn poll_rewrite(&mut self, cx: &mut Context<'_>, len: usize) -> Poll<io::Result<usize>> {
        loop {
            let Some((bytes, sent)) = &mut self.rewrite else {
                return Poll::Ready(Ok(len));
            };
            if *sent == bytes.len() {
                return Poll::Ready(Ok(len));
            }
            let result = Pin::new(&mut self.stream).poll_write(cx, &bytes[*sent..]);
            match result {
                Poll::Ready(Ok(n)) => {
                    *sent += n;
                    self.stall = None;
                }
                Poll::Ready(Err(e)) => return Poll::Ready(Err(e)),
                Poll::Pending => return self.pending_write(cx),
            }
        }
    }

    /// Turns a write that has made no progress for the write timeout into
    /// an error.
    fn pending_write<T>(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<T>> {
        let timeout = self.write_timeout;
        let stall = self
            .stall
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(timeout)));
        match stall.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "the client accepted nothing within the write timeout",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }

    fn wrote<T>(
        &mut self,
        result: Poll<io::Result<T>>,
        cx: &mut Context<'_>,
    ) -> Poll<io::Result<T>> {
        match result {
            Poll::Pending => self.pending_write(cx),
            ready => {
                self.stall = None;
                ready
            }
        }
    }
}

impl AsyncRead for Io {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let before = buf.filled().len();
        let result = Pin::new(&mut self.stream).poll_read(cx, buf);
        if buf.filled().len() > before {
            self.conn.received();
        }
        result
    }
}

impl AsyncWrite for Io {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        if self.rewrite.is_none() {
            self.rewrite = hyper_refusal(buf).map(|s| (refusal_problem(s), 0));
        }
        if self.rewrite.is_some() {
            return self.poll_rewrite(cx, buf.len());
        }
        let result = Pin::new(&mut self.stream).poll_write(cx, buf);
        self.wrote(result, cx)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        if self.rewrite.is_none() {
            self.rewrite = bufs
                .first()
                .and_then(|b| hyper_refusal(b))
                .map(|s| (refusal_problem(s), 0));
        }
        if self.rewrite.is_some() {
            return self.poll_rewrite(cx, bufs.iter().map(|b| b.len()).sum());
        }
        let result = Pin::new(&mut self.stream).poll_write_vectored(cx, bufs);
        self.wrote(result, cx)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let result = Pin::new(&mut self.stream).poll_flush(cx);
        self.wrote(result, cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let result = Pin::new(&mut self.stream).poll_shutdown(cx);
        self.wrote(result, cx)
    }
}

/// Serves `router` on `listener` until `shutdown` completes, then stops
/// accepting, lets each connection finish the request it is answering, and
/// returns once every HTTP connection has closed (upgraded WebSocket
/// connections live on in their sessions).
pub async fn run(
    listener: TcpListener,
    router: Router,
    limits: Limits,
    state: Arc<AppState>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) {
    let registry = Arc::new(Registry {
        open: state.connections_open.clone(),
        next_id: AtomicU64::new(0),
        http: Mutex::default(),
    });
    let refusals = Arc::new(Semaphore::new(MAX_REFUSALS));
    let (closing, _) = watch::channel(false);
    tokio::pin!(shutdown);
    loop {
        let (stream, _peer) = tokio::select! {
            () = &mut shutdown => break,
            accepted = listener.accept() => match accepted {
                Ok(pair) => pair,
                Err(e) => {
                    accept_failed(&e, &registry, &state.metrics).await;
                    continue;
                }
            },
        };
        if registry.open.load(Ordering::Relaxed) >= limits.max_connections
            && registry.evict_quietest(1) == 0
        {
            state.metrics.record_shed(Shed::TooManyConnections);
            refuse(stream, &refusals);
            continue;
        }
        let _ = stream.set_nodelay(true);
        registry.open.fetch_add(1, Ordering::Relaxed);
        let id = registry.next_id.fetch_add(1, Ordering::Relaxed);
        let conn = Arc::new(Conn::new(Instant::now()));
        registry.http().insert(id, conn.clone());
        let io = Io {
            stream,
            conn: conn.clone(),
            write_timeout: limits.write_timeout,
            rewrite: None,
            stall: None,
            _counted: Counted(registry.clone()),
        };
        let task = serve_connection(
            io,
            conn,
            router.clone(),
            limits,
            state.clone(),
            closing.subscribe(),
        );
        let registry = registry.clone();
        tokio::spawn(async move {
            task.await;
            registry.http().remove(&id);
        });
    }
    closing.send_replace(true);
    // Each connection closes after the request it is answering.
    while !registry.http().is_empty() {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// Connections closed at once to make room when the descriptors run out.
const EVICT_BATCH: usize = 32;

/// A failed accept: out of file descriptors makes room by closing the
/// quietest connections; anything else is retried after a pause.
async fn accept_failed(e: &io::Error, registry: &Registry, metrics: &Metrics) {
    let out_of_descriptors = matches!(e.raw_os_error(), Some(23 | 24)); // ENFILE, EMFILE
    let evicted = if out_of_descriptors {
        registry.evict_quietest(EVICT_BATCH)
    } else {
        0
    };
    if evicted > 0 {
        for _ in 0..evicted {
            metrics.record_shed(Shed::TooManyConnections);
        }
        tracing::warn!(error = %e, closing = evicted, "out of file descriptors: closing the quietest connections");
        // Their tasks close them in a moment.
        tokio::time::sleep(Duration::from_millis(1)).await;
    } else {
        tracing::warn!(error = %e, "accepting a connection failed");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Answers 503 and closes, within a second; past `MAX_REFUSALS` at once,
/// just closes.
fn refuse(mut stream: TcpStream, refusals: &Arc<Semaphore>) {
    let Ok(permit) = refusals.clone().try_acquire_owned() else {
        return;
    };
    let refusal = format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\n\
         retry-after: 1\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{REFUSAL_BODY}",
        REFUSAL_BODY.len()
    );
    tokio::spawn(async move {
        let _permit = permit;
        let _ = tokio::time::timeout(REFUSAL_TIMEOUT, async {
            stream.write_all(refusal.as_bytes()).await?;
            stream.shutdown().await
        })
        .await;
    });
}

/// One connection's HTTP/1 exchange, watched by its timeouts.
async fn serve_connection(
    io: Io,
    conn: Arc<Conn>,
    router: Router,
    limits: Limits,
    state: Arc<AppState>,
    mut closing: watch::Receiver<bool>,
) {
    let service_conn = conn.clone();
    let service = hyper::service::service_fn(move |request: hyper::Request<Incoming>| {
        service_conn.begin();
        let in_flight = InFlight(service_conn.clone());
        let answer = router.clone().oneshot(request.map(Body::new));
        async move {
            let response = answer.await;
            drop(in_flight);
            response
        }
    });
    let mut builder = hyper::server::conn::http1::Builder::new();
    // hyper's own header timeout would also count the quiet time between
    // requests; ours starts at a request's first byte.
    builder.timer(TokioTimer::new()).header_read_timeout(None);
    let connection = builder
        .serve_connection(TokioIo::new(io), service)
        .with_upgrades();
    tokio::pin!(connection);
    let mut closing_sent = false;
    loop {
        let (at, expiry) = conn.next_expiry(&limits);
        // Once closing, the keep-alive timeout has nothing left to do.
        let armed = !(closing_sent && expiry == Some(Expiry::KeepAlive));
        tokio::select! {
            result = connection.as_mut() => {
                conn.http_done.store(true, Ordering::Relaxed);
                if let Err(e) = result {
                    tracing::debug!(error = %e, "connection ended with an error");
                }
                return;
            }
            () = conn.wake.notified() => {
                if conn.evicted.load(Ordering::Relaxed) && !closing_sent {
                    closing_sent = true;
                    connection.as_mut().graceful_shutdown();
                }
            }
            _ = closing.wait_for(|c| *c), if !closing_sent => {
                closing_sent = true;
                connection.as_mut().graceful_shutdown();
            }
            () = tokio::time::sleep_until(at), if armed => {
                // The clock may have moved since: only a timeout still due fires.
                let (due, now_expiry) = conn.next_expiry(&limits);
                if due > Instant::now() || now_expiry != expiry {
                    continue;
                }
                match expiry {
                    Some(Expiry::Header) => {
                        state.metrics.record_shed(Shed::HeaderTimeout);
                        tracing::debug!("request headers too slow: closing the connection");
                        return;
                    }
                    Some(Expiry::KeepAlive) if !closing_sent => {
                        closing_sent = true;
                        connection.as_mut().graceful_shutdown();
                    }
                    _ => {}
                }
            }
        }
    }
}
