//! With no display and no viewer, the binary serves Rerun's bundled web viewer on localhost,
//! prints its URL, and keeps serving after the run: the page is fetched over HTTP while the
//! process waits to be interrupted.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{free_port, serve_web_viewer};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

fn http_get(port: u16, path: &str) -> String {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut body = Vec::new();
    let _ = stream.read_to_end(&mut body);
    String::from_utf8_lossy(&body).into_owned()
}

#[test]
fn the_web_viewer_is_served_when_nothing_else_can_show_the_run() {
    let (web, grpc) = (free_port(), free_port());
    let mut child = serve_web_viewer(web, grpc, "0.2", false);
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let started = Instant::now();
    let mut url = None;
    let mut still_serving = false;
    while started.elapsed() < Duration::from_secs(120) {
        let Some(Ok(line)) = lines.next() else { break };
        if line.contains("open http://") {
            url = line
                .split_whitespace()
                .find(|w| w.starts_with("http://"))
                .map(str::to_owned);
        }
        if line.contains("keeps serving") {
            still_serving = true;
            break;
        }
    }
    let url = url.expect("the binary prints the web viewer's URL");
    assert!(
        url.contains(&format!(":{web}"))
            && url.contains(&format!("{grpc}%2Fproxy").replace("%2F", "/")),
        "{url}"
    );
    assert!(still_serving, "the run ended and the viewer keeps serving");
    let page = http_get(web, "/");
    assert!(
        page.starts_with("HTTP/1.1 200"),
        "{}",
        &page[..page.len().min(300)]
    );
    assert!(page.to_lowercase().contains("<html"), "an HTML page");
    // The gRPC endpoint the page connects to answers too.
    assert!(TcpStream::connect(("127.0.0.1", grpc)).is_ok());
    child.kill().unwrap();
    child.wait().unwrap();
}
