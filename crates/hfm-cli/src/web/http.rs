//! The smallest HTTP/1.1 server that serves the page: GET and HEAD of files
//! held in memory, one thread per connection, one request per connection.
//!
//! Written here rather than taken from a crate: tiny_http 0.12 was used first
//! and found wanting. Its task pool can leave a new connection queued behind
//! idle keep-alive connections (the idle count it reads is stale when two
//! connections arrive together), and Chromium opens seven at once for this
//! page: four of eight loads in headless Chromium stalled on the seventh file
//! (tests/browser). axum would serve these files well, at the price of an
//! async runtime in the binary for ten static files. Here each connection has
//! its own thread and ends after its answer (`Connection: close`), so no
//! request waits for another; a browser on this machine needs no more.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::thread;
use std::time::Duration;

/// An answer: status, content type and body.
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: &'static [u8],
    /// Extra header lines (`Name: value`).
    pub headers: &'static [&'static str],
}

/// A request that is larger than this (request line and headers) is refused.
const MAX_HEAD: usize = 16 * 1024;
/// A client that sends nothing for this long is dropped.
const IDLE: Duration = Duration::from_secs(10);

/// Answer every GET or HEAD on `listener` with `answer(path)`, each connection on
/// its own thread; returns only if the listener fails.
pub fn serve(
    listener: TcpListener,
    answer: fn(&str) -> Reply,
) -> std::io::Result<std::convert::Infallible> {
    loop {
        let (stream, _) = listener.accept()?;
        thread::spawn(move || {
            // A browser that went away is not an error of the server.
            let _ = connection(stream, answer);
        });
    }
}

fn connection(stream: TcpStream, answer: fn(&str) -> Reply) -> std::io::Result<()> {
    stream.set_read_timeout(Some(IDLE))?;
    stream.set_write_timeout(Some(IDLE))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let head = read_head(&mut reader)?;
    let head_only = matches!(&head, Some((m, _)) if m == "HEAD");
    let reply = match &head {
        Some((method, path)) if method == "GET" || method == "HEAD" => answer(path),
        Some(_) => Reply {
            status: 405,
            content_type: "text/plain",
            body: b"method not allowed\n",
            headers: &["Allow: GET, HEAD"],
        },
        None => Reply {
            status: 400,
            content_type: "text/plain",
            body: b"bad request\n",
            headers: &[],
        },
    };
    let mut out = stream;
    write_reply(&mut out, &reply, head_only)?;
    out.flush()?;
    // Close our side, then let the client close its own: closing with its
    // bytes unread would reset the connection and could lose the answer.
    out.shutdown(Shutdown::Write)?;
    let mut rest = [0u8; 512];
    while reader
        .get_mut()
        .read(&mut rest)
        .map(|n| n > 0)
        .unwrap_or(false)
    {}
    Ok(())
}

/// The request line's method and path, after reading the whole head; `None`
/// for a request that is not HTTP or too large.
fn read_head(reader: &mut impl BufRead) -> std::io::Result<Option<(String, String)>> {
    let mut first = String::new();
    let mut size = reader
        .by_ref()
        .take(MAX_HEAD as u64)
        .read_line(&mut first)?;
    let mut parts = first.split_whitespace();
    let (Some(method), Some(path), Some(version)) = (parts.next(), parts.next(), parts.next())
    else {
        return Ok(None);
    };
    if !version.starts_with("HTTP/1.") {
        return Ok(None);
    }
    loop {
        let mut line = String::new();
        let n = reader.by_ref().take(MAX_HEAD as u64).read_line(&mut line)?;
        size += n;
        if n == 0 || size > MAX_HEAD {
            return Ok(None);
        }
        if line == "\r\n" || line == "\n" {
            return Ok(Some((method.to_string(), path.to_string())));
        }
    }
}

fn write_reply(out: &mut impl Write, r: &Reply, head_only: bool) -> std::io::Result<()> {
    let reason = match r.status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        _ => "",
    };
    let mut head = format!(
        "HTTP/1.1 {} {reason}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\n",
        r.status,
        r.content_type,
        r.body.len()
    );
    for h in r.headers {
        head.push_str(h);
        head.push_str("\r\n");
    }
    head.push_str("\r\n");
    out.write_all(head.as_bytes())?;
    if !head_only {
        out.write_all(r.body)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(text: &str) -> Option<(String, String)> {
        read_head(&mut BufReader::new(text.as_bytes())).unwrap()
    }

    #[test]
    fn a_request_head_gives_its_method_and_path() {
        let h = head("GET /app.js?x=1 HTTP/1.1\r\nHost: a\r\nAccept: */*\r\n\r\n");
        assert_eq!(h, Some(("GET".into(), "/app.js?x=1".into())));
    }

    #[test]
    fn what_is_not_an_http_request_is_refused() {
        assert_eq!(head("hello\r\n\r\n"), None);
        assert_eq!(head("GET / SPDY/3\r\n\r\n"), None);
        // Cut off before the blank line.
        assert_eq!(head("GET / HTTP/1.1\r\nHost: a\r\n"), None);
        let huge = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(MAX_HEAD));
        assert_eq!(head(&huge), None);
    }

    #[test]
    fn a_head_request_gets_the_length_without_the_body() {
        let r = Reply {
            status: 200,
            content_type: "text/plain",
            body: b"12345",
            headers: &["Cache-Control: no-cache"],
        };
        let mut out = Vec::new();
        write_reply(&mut out, &r, true).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("HTTP/1.1 200 OK\r\n"));
        assert!(text.contains("Content-Length: 5\r\n"));
        assert!(text.contains("Cache-Control: no-cache\r\n"));
        assert!(text.ends_with("\r\n\r\n"));
    }
}
