//! The plain C ABI of the WebAssembly module, for the page's loader
//! (`page/worker.js`).
//!
//! One request at a time: the page asks for room with [`hfm_request`], writes
//! the UTF-8 JSON request there, calls [`hfm_answer`], and reads the answer
//! from [`hfm_answer_ptr`] / [`hfm_answer_len`] (views of the memory must be
//! made after the call: answering may grow it). The buffers belong to this
//! module; nothing is freed by the page.
#![allow(unsafe_code)] // `#[no_mangle]` on the four exports, nothing else.

use std::cell::RefCell;

thread_local! {
    static REQUEST: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
    static ANSWER: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Room for a request of `len` bytes; the page writes it at the address
/// returned.
#[no_mangle]
pub extern "C" fn hfm_request(len: usize) -> *mut u8 {
    REQUEST.with(|b| {
        let mut b = b.borrow_mut();
        b.clear();
        b.resize(len, 0);
        b.as_mut_ptr()
    })
}

/// Answer the request written: 0 if it succeeded (the answer is JSON), 1 if
/// it failed (the answer is the message).
#[no_mangle]
pub extern "C" fn hfm_answer() -> u32 {
    let request = REQUEST.with(|b| std::mem::take(&mut *b.borrow_mut()));
    let (code, text) = match std::str::from_utf8(&request).map(crate::handle) {
        Ok(Ok(json)) => (0, json),
        Ok(Err(message)) => (1, message),
        Err(_) => (1, "bad request: not UTF-8".to_string()),
    };
    ANSWER.with(|a| *a.borrow_mut() = text.into_bytes());
    code
}

/// Address of the last answer.
#[no_mangle]
pub extern "C" fn hfm_answer_ptr() -> *const u8 {
    ANSWER.with(|a| a.borrow().as_ptr())
}

/// Length of the last answer, bytes.
#[no_mangle]
pub extern "C" fn hfm_answer_len() -> usize {
    ANSWER.with(|a| a.borrow().len())
}
