//! `hapsuit._core.FaultProxy`: the fault proxy (crate hapsuit-faultproxy) on its own thread,
//! without the GIL: bound at construction (so its port is known), then started, blacked out
//! and resumed, stopped; `join` gives its account ([`ProxyReport`]) as a dict.

use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use hapsuit_faultproxy::{Control, Proxy, ProxyConfig, ProxyError, ProxyReport};
use hapsuit_proto::SuitKey;
use hapsuit_runtime::clock::Clock;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{from_py_or_default, to_py};
use crate::errors::value_error;

fn address(host: &str, port: u16) -> PyResult<SocketAddr> {
    (host, port)
        .to_socket_addrs()
        .map_err(|e| PyValueError::new_err(format!("{host}:{port}: {e}")))?
        .next()
        .ok_or_else(|| PyValueError::new_err(format!("{host}:{port}: no address")))
}

/// The fault proxy between the boards (which send to `listen_host:listen_port`) and the host.
#[pyclass(name = "FaultProxy", module = "hapsuit._core")]
pub struct PyFaultProxy {
    proxy: Mutex<Option<(Proxy, Clock)>>,
    control: Arc<Control>,
    handle: Mutex<Option<JoinHandle<Result<ProxyReport, ProxyError>>>>,
    listen: SocketAddr,
}

#[pymethods]
impl PyFaultProxy {
    #[new]
    #[pyo3(signature = (*, host, port, listen_host = "127.0.0.1", listen_port = 0, clock_scale = 1.0, duration_s, seed = 1,
        to_host = None, to_board = None, attacks = None, wrong_key = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(host: &str, port: u16, listen_host: &str, listen_port: u16, clock_scale: f64, duration_s: f64, seed: u64,
           to_host: Option<&Bound<'_, PyDict>>, to_board: Option<&Bound<'_, PyDict>>, attacks: Option<&Bound<'_, PyDict>>,
           wrong_key: Option<&[u8]>) -> PyResult<Self> {
        let wrong_key: [u8; 32] = match wrong_key {
            Some(k) => k.try_into().map_err(|_| PyValueError::new_err(format!("wrong_key: expected 32 bytes, got {}", k.len())))?,
            None => [0xA5; 32],
        };
        let config = ProxyConfig {
            listen: address(listen_host, listen_port)?,
            host: address(host, port)?,
            to_host: from_py_or_default(to_host.map(|d| d.as_any()), "to_host")?,
            to_board: from_py_or_default(to_board.map(|d| d.as_any()), "to_board")?,
            attacks: from_py_or_default(attacks.map(|d| d.as_any()), "attacks")?,
            wrong_key: SuitKey::from_bytes(wrong_key),
            duration_s,
            seed,
        };
        let clock = Clock::scaled(clock_scale).map_err(value_error)?;
        let proxy = Proxy::bind(config).map_err(value_error)?;
        let listen = proxy.listen_addr();
        Ok(Self { proxy: Mutex::new(Some((proxy, clock))), control: Arc::new(Control::default()), handle: Mutex::new(None), listen })
    }

    /// The port the boards must send to.
    #[getter]
    fn listen_port(&self) -> u16 {
        self.listen.port()
    }

    /// Starts forwarding (once).
    fn start(&self) -> PyResult<()> {
        let (proxy, clock) = self.proxy.lock().expect("lock").take().ok_or_else(|| PyRuntimeError::new_err("the fault proxy was already started"))?;
        let control = self.control.clone();
        *self.handle.lock().expect("lock") = Some(std::thread::spawn(move || proxy.run(&clock, &control)));
        Ok(())
    }

    /// Stops (`True`) or resumes (`False`) forwarding from the boards to the host.
    fn blackout(&self, on: bool) {
        self.control.blackout.store(on, Ordering::Relaxed);
    }

    /// Tells the proxy to stop (then `join`).
    fn stop(&self) {
        self.control.stop.store(true, Ordering::Relaxed);
    }

    /// Whether its thread still runs.
    #[getter]
    fn running(&self) -> bool {
        self.handle.lock().expect("lock").as_ref().is_some_and(|h| !h.is_finished())
    }

    /// Waits for the end (its duration, or `stop`) and returns its account.
    fn join<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let handle = self.handle.lock().expect("lock").take().ok_or_else(|| PyRuntimeError::new_err("the fault proxy is not running"))?;
        let report = py.detach(|| handle.join()).map_err(|_| PyRuntimeError::new_err("the fault proxy's thread panicked"))?;
        to_py(py, &report.map_err(value_error)?)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFaultProxy>()
}
