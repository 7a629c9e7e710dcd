//! Linux's receive timestamps (`SO_TIMESTAMPNS`, socket(7)): the kernel stamps each datagram with
//! the real-time clock when it enters the host; `recvmmsg` returns the stamps beside the data.
//! [`RecvBatch`] reads up to [`BATCH`] waiting datagrams, stamps included, in one `recvmmsg` call
//! instead of one `recvmsg` each: under load (hundreds of boards) the receive path then pays one
//! system call per batch.

use std::io;
use std::mem::{size_of, zeroed, MaybeUninit};
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, SocketAddrV4, SocketAddrV6};
use std::os::fd::AsRawFd;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Asks the kernel to stamp the socket's datagrams. Without it (refused), reads carry no stamp
/// and the endpoint falls back to the read time.
pub fn enable(socket: &impl AsRawFd) -> bool {
    let on: libc::c_int = 1;
    // SAFETY: a valid descriptor and an int option of the size given.
    unsafe {
        libc::setsockopt(socket.as_raw_fd(), libc::SOL_SOCKET, libc::SO_TIMESTAMPNS, (&on as *const libc::c_int).cast(), size_of::<libc::c_int>() as libc::socklen_t) == 0
    }
}

/// Datagrams read per `recvmmsg` call.
pub const BATCH: usize = 32;

/// Control-message room per datagram: one timespec message (and any other the kernel adds),
/// aligned as cmsghdr.
const CONTROL_WORDS: usize = 16;

/// One datagram read ahead: its length (as received, before any cut to the caller's buffer),
/// sender and kernel stamp.
#[derive(Clone, Copy)]
struct Slot {
    len: usize,
    /// Longer than the slot: cut by the kernel.
    cut: bool,
    from: SocketAddr,
    stamp: Option<SystemTime>,
}

/// Datagrams read ahead by one `recvmmsg`, handed out one at a time, oldest first.
pub struct RecvBatch {
    data: Vec<[u8; super::MAX_DATAGRAM]>,
    slots: Vec<Slot>,
    next: usize,
}

impl Default for RecvBatch {
    fn default() -> Self {
        Self { data: vec![[0u8; super::MAX_DATAGRAM]; BATCH], slots: Vec::with_capacity(BATCH), next: 0 }
    }
}

impl RecvBatch {
    /// The next datagram into `buf` (cut to its length): its length in `buf`, whether it filled
    /// `buf` (it may have been longer), sender, and how long ago the kernel received it. Reads a
    /// new batch when the last is used up; `WouldBlock` when nothing is waiting.
    pub fn recv_from(&mut self, socket: &impl AsRawFd, buf: &mut [u8]) -> io::Result<(usize, bool, SocketAddr, Option<Duration>)> {
        if self.next == self.slots.len() {
            self.fill(socket)?;
        }
        let (k, slot) = (self.next, self.slots[self.next]);
        self.next += 1;
        let len = slot.len.min(buf.len()).min(super::MAX_DATAGRAM);
        buf[..len].copy_from_slice(&self.data[k][..len]);
        let age = slot.stamp.and_then(|t| SystemTime::now().duration_since(t).ok());
        Ok((len, slot.cut || slot.len >= buf.len(), slot.from, age))
    }

    /// One `recvmmsg` of up to [`BATCH`] waiting datagrams (at least one, else `WouldBlock`).
    fn fill(&mut self, socket: &impl AsRawFd) -> io::Result<()> {
        self.slots.clear();
        self.next = 0;
        // SAFETY (all the zeroed below): plain C structs; every pointer set below outlives the call.
        let mut addrs: [libc::sockaddr_storage; BATCH] = unsafe { zeroed() };
        let mut control = [[MaybeUninit::<u64>::uninit(); CONTROL_WORDS]; BATCH];
        let mut iov: [libc::iovec; BATCH] = unsafe { zeroed() };
        let mut msgs: [libc::mmsghdr; BATCH] = unsafe { zeroed() };
        for k in 0..BATCH {
            iov[k] = libc::iovec { iov_base: self.data[k].as_mut_ptr().cast(), iov_len: super::MAX_DATAGRAM };
            let h = &mut msgs[k].msg_hdr;
            h.msg_name = (&mut addrs[k] as *mut libc::sockaddr_storage).cast();
            h.msg_namelen = size_of::<libc::sockaddr_storage>() as libc::socklen_t;
            h.msg_iov = &mut iov[k];
            h.msg_iovlen = 1;
            h.msg_control = control[k].as_mut_ptr().cast();
            h.msg_controllen = size_of_val(&control[k]) as _;
        }
        // SAFETY: a valid descriptor and BATCH mmsghdrs whose buffers are ours. MSG_DONTWAIT:
        // what is waiting now, never a wait for the rest of the batch.
        let n = unsafe { libc::recvmmsg(socket.as_raw_fd(), msgs.as_mut_ptr(), BATCH as libc::c_uint, libc::MSG_DONTWAIT, std::ptr::null_mut()) };
        if n < 0 {
            return Err(io::Error::last_os_error());
        }
        for m in &msgs[..n as usize] {
            // SAFETY: the kernel filled msg_name with a sockaddr of the family it names.
            let from = socket_addr(unsafe { &*m.msg_hdr.msg_name.cast::<libc::sockaddr_storage>() })
                .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidData, "recvmmsg: a sender address of an unknown family"))?;
            let cut = m.msg_hdr.msg_flags & libc::MSG_TRUNC != 0;
            self.slots.push(Slot { len: m.msg_len as usize, cut, from, stamp: stamp(&m.msg_hdr) });
        }
        if self.slots.is_empty() {
            return Err(io::ErrorKind::WouldBlock.into());
        }
        Ok(())
    }
}

/// The `SCM_TIMESTAMPNS` message's time, if the kernel sent one.
fn stamp(msg: &libc::msghdr) -> Option<SystemTime> {
    // SAFETY: the CMSG_* walk stays within msg_controllen, as the kernel filled it.
    unsafe {
        let mut c = libc::CMSG_FIRSTHDR(msg);
        while !c.is_null() {
            if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SCM_TIMESTAMPNS {
                let ts: libc::timespec = std::ptr::read_unaligned(libc::CMSG_DATA(c).cast());
                return Some(UNIX_EPOCH + Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32));
            }
            c = libc::CMSG_NXTHDR(msg, c);
        }
    }
    None
}

fn socket_addr(addr: &libc::sockaddr_storage) -> Option<SocketAddr> {
    // SAFETY: the family says which sockaddr the storage holds.
    unsafe {
        match i32::from(addr.ss_family) {
            libc::AF_INET => {
                let a = &*(addr as *const libc::sockaddr_storage).cast::<libc::sockaddr_in>();
                Some(SocketAddrV4::new(Ipv4Addr::from(u32::from_be(a.sin_addr.s_addr)), u16::from_be(a.sin_port)).into())
            }
            libc::AF_INET6 => {
                let a = &*(addr as *const libc::sockaddr_storage).cast::<libc::sockaddr_in6>();
                Some(SocketAddrV6::new(Ipv6Addr::from(a.sin6_addr.s6_addr), u16::from_be(a.sin6_port), a.sin6_flowinfo, a.sin6_scope_id).into())
            }
            _ => None,
        }
    }
}
