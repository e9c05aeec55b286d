//! Cyclone DDS's C library as a carrier of CDR bytes, for hosts where RustDDS cannot connect:
//! a machine whose only interface is `lo`, or `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` /
//! `ROS_LOCALHOST_ONLY=1` on the ROS side (RustDDS drops loopback by design; docs/ros2.md).
//!
//! The library is loaded at run time (`dlopen`), so building coplan needs no C toolchain and no
//! Cyclone headers, and a machine without Cyclone still runs everything else. Only Cyclone DDS
//! 0.10 is supported (Debian 12's `libddsc0debian`, built with shared memory support): the
//! custom type below mirrors that version's `ddsi_sertype` / `ddsi_serdata` layouts (measured
//! with its headers: sertype 80 bytes, serdata 72, ops tables of 14 and 17 pointers). Another
//! version is refused by name, never guessed at.
//!
//! Cyclone normally serialises C structs described by IDL-generated descriptors. We give it a
//! *raw* type instead, the same way rmw_cyclonedds and Cyclone's Python binding do: its samples
//! are byte strings that already hold the CDR encoding (with its four-byte encapsulation
//! header), so the message layouts stay the ones in [`crate::msg`], encoded by the same code as
//! on RustDDS. The type is keyless (every ROS topic is), so the key operations are trivial.
//!
//! Everything unsafe is in this file: the function table, the two `ops` tables, and the
//! callbacks Cyclone calls on its own threads. The rest of the bridge sees [`Participant`],
//! [`Writer`] and [`Reader`].

// The project denies unsafe code; a foreign-function interface cannot avoid it, and this module
// is the one place it is allowed.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

/// A Cyclone entity handle (negative: an error code).
type Entity = i32;

/// What a ROS QoS needs: reliability, durability, history depth, optional lifespan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Reliable (else best effort).
    pub reliable: bool,
    /// Transient-local (else volatile).
    pub transient_local: bool,
    /// Keep-last depth.
    pub depth: i32,
    /// Lifespan, nanoseconds.
    pub lifespan_ns: Option<i64>,
}

/// Why Cyclone could not be used.
#[derive(Clone, PartialEq, Eq)]
pub struct CycloneError(pub String);

impl std::fmt::Display for CycloneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The message itself (error reports print errors with `{:?}`).
impl std::fmt::Debug for CycloneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

fn err(what: &str, rc: i32) -> CycloneError {
    CycloneError(format!("{what}: Cyclone DDS error {rc}"))
}

/// Called by Cyclone when a reader has data: `arg` is the reader's [`Notify`].
type DataAvailable = unsafe extern "C" fn(reader: Entity, arg: *mut c_void);

/// The functions of libddsc this carrier uses.
struct Lib {
    create_domain: unsafe extern "C" fn(u32, *const c_char) -> Entity,
    create_participant: unsafe extern "C" fn(u32, *const c_void, *const c_void) -> Entity,
    create_topic_sertype: unsafe extern "C" fn(
        Entity,
        *const c_char,
        *mut *mut c_void,
        *const c_void,
        *const c_void,
        *const c_void,
    ) -> Entity,
    create_writer: unsafe extern "C" fn(Entity, Entity, *const c_void, *const c_void) -> Entity,
    create_reader: unsafe extern "C" fn(Entity, Entity, *const c_void, *const c_void) -> Entity,
    write_ts: unsafe extern "C" fn(Entity, *const c_void, i64) -> i32,
    wait_for_acks: unsafe extern "C" fn(Entity, i64) -> i32,
    takecdr: unsafe extern "C" fn(Entity, *mut *mut c_void, u32, *mut SampleInfo, u32) -> i32,
    delete: unsafe extern "C" fn(Entity) -> i32,
    get_guid: unsafe extern "C" fn(Entity, *mut [u8; 16]) -> i32,
    requested_incompatible: unsafe extern "C" fn(Entity, *mut IncompatibleStatus) -> i32,
    offered_incompatible: unsafe extern "C" fn(Entity, *mut IncompatibleStatus) -> i32,
    create_qos: unsafe extern "C" fn() -> *mut c_void,
    delete_qos: unsafe extern "C" fn(*mut c_void),
    qset_reliability: unsafe extern "C" fn(*mut c_void, c_int, i64),
    qset_durability: unsafe extern "C" fn(*mut c_void, c_int),
    qset_history: unsafe extern "C" fn(*mut c_void, c_int, i32),
    qset_durability_service: unsafe extern "C" fn(*mut c_void, i64, c_int, i32, i32, i32, i32),
    qset_lifespan: unsafe extern "C" fn(*mut c_void, i64),
    create_listener: unsafe extern "C" fn(*mut c_void) -> *mut c_void,
    delete_listener: unsafe extern "C" fn(*mut c_void),
    lset_data_available: unsafe extern "C" fn(*mut c_void, DataAvailable),
    sertype_init:
        unsafe extern "C" fn(*mut c_void, *const c_char, *const c_void, *const c_void, bool),
    sertype_fini: unsafe extern "C" fn(*mut c_void),
    serdata_init: unsafe extern "C" fn(*mut c_void, *const c_void, c_int),
    serdata_unref: unsafe extern "C" fn(*mut c_void),
    sertype_ops: SertypeOps,
    serdata_ops: SerdataOps,
}

// SAFETY: the table holds function addresses and two immutable ops tables; libddsc's functions
// are thread-safe.
unsafe impl Send for Lib {}
unsafe impl Sync for Lib {}

/// `dds_sample_info_t` (64 bytes in 0.10).
#[repr(C)]
#[derive(Clone, Copy)]
struct SampleInfo {
    sample_state: u32,
    view_state: u32,
    instance_state: u32,
    valid_data: bool,
    source_timestamp: i64,
    instance_handle: u64,
    publication_handle: u64,
    disposed_generation_count: u32,
    no_writers_generation_count: u32,
    sample_rank: u32,
    generation_rank: u32,
    absolute_generation_rank: u32,
}

/// `dds_requested_incompatible_qos_status_t` (the offered one has the same layout).
#[repr(C)]
#[derive(Default)]
struct IncompatibleStatus {
    total_count: u32,
    total_count_change: i32,
    last_policy_id: u32,
}

/// `struct ddsi_sertype_ops` of 0.10.
#[repr(C)]
struct SertypeOps {
    version: *const c_void,
    arg: *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    zero_samples: unsafe extern "C" fn(*const c_void, *mut c_void, usize),
    realloc_samples:
        unsafe extern "C" fn(*mut *mut c_void, *const c_void, *mut c_void, usize, usize),
    free_samples: unsafe extern "C" fn(*const c_void, *mut *mut c_void, usize, u32),
    equal: unsafe extern "C" fn(*const c_void, *const c_void) -> bool,
    hash: unsafe extern "C" fn(*const c_void) -> u32,
    type_id: *const c_void,
    type_map: *const c_void,
    type_info: *const c_void,
    derive_sertype: *const c_void,
    get_serialized_size: unsafe extern "C" fn(*const c_void, *const c_void) -> usize,
    serialize_into: unsafe extern "C" fn(*const c_void, *const c_void, *mut c_void, usize) -> bool,
}

/// `struct ddsi_serdata_ops` of 0.10 with shared memory support (17 entries).
#[repr(C)]
struct SerdataOps {
    eqkey: unsafe extern "C" fn(*const c_void, *const c_void) -> bool,
    get_size: unsafe extern "C" fn(*const c_void) -> u32,
    from_ser: unsafe extern "C" fn(*const c_void, c_int, *const RData, usize) -> *mut c_void,
    from_ser_iov:
        unsafe extern "C" fn(*const c_void, c_int, usize, *const IoVec, usize) -> *mut c_void,
    from_keyhash: unsafe extern "C" fn(*const c_void, *const c_void) -> *mut c_void,
    from_sample: unsafe extern "C" fn(*const c_void, c_int, *const c_void) -> *mut c_void,
    to_ser: unsafe extern "C" fn(*const c_void, usize, usize, *mut c_void),
    to_ser_ref: unsafe extern "C" fn(*const c_void, usize, usize, *mut IoVec) -> *mut c_void,
    to_ser_unref: unsafe extern "C" fn(*mut c_void, *const IoVec),
    to_sample:
        unsafe extern "C" fn(*const c_void, *mut c_void, *mut *mut c_void, *mut c_void) -> bool,
    to_untyped: unsafe extern "C" fn(*const c_void) -> *mut c_void,
    untyped_to_sample: unsafe extern "C" fn(
        *const c_void,
        *const c_void,
        *mut c_void,
        *mut *mut c_void,
        *mut c_void,
    ) -> bool,
    free: unsafe extern "C" fn(*mut c_void),
    print: unsafe extern "C" fn(*const c_void, *const c_void, *mut c_char, usize) -> usize,
    get_keyhash: unsafe extern "C" fn(*const c_void, *mut u8, bool),
    get_sample_size: *const c_void,
    from_iox_buffer: *const c_void,
}

/// `struct iovec`.
#[repr(C)]
struct IoVec {
    base: *mut c_void,
    len: usize,
}

/// The leading fields of `struct nn_rdata` (a received fragment) of 0.10.
#[repr(C)]
struct RData {
    rmsg: *const u8,
    nextfrag: *const RData,
    min: u32,
    maxp1: u32,
    submsg_zoff: u16,
    payload_zoff: u16,
}

/// `sizeof (struct nn_rmsg)`: a fragment's payload starts this far after its message.
const RMSG_SIZE: usize = 48;
/// `sizeof (struct ddsi_sertype)`.
const SERTYPE_SIZE: usize = 80;
/// `sizeof (struct ddsi_serdata)`.
const SERDATA_SIZE: usize = 72;
/// `offsetof (struct ddsi_sertype, serdata_basehash)`.
const SERTYPE_BASEHASH: usize = 16;
/// `offsetof (struct ddsi_sertype, type_name)`.
const SERTYPE_TYPE_NAME: usize = 32;
/// `offsetof (struct ddsi_serdata, hash)`.
const SERDATA_HASH: usize = 8;
/// `offsetof (struct ddsi_serdata, refc)`.
const SERDATA_REFC: usize = 12;
/// `offsetof (struct ddsi_serdata, type)`.
const SERDATA_TYPE: usize = 24;

/// Every size and offset of Cyclone 0.10's structs that this module assumes, named by the C
/// expression that gives it (`sizeof (…)`, `offsetof (…, …)`), for a check against the
/// installed headers (`scripts/test` compiles a probe with them: the test
/// `layouts_match_the_installed_cyclone_headers`).
pub fn assumed_layout() -> Vec<(&'static str, usize)> {
    use std::mem::{offset_of, size_of};
    vec![
        ("sizeof (struct ddsi_sertype)", SERTYPE_SIZE),
        ("sizeof (struct ddsi_serdata)", SERDATA_SIZE),
        ("sizeof (struct nn_rmsg)", RMSG_SIZE),
        ("sizeof (dds_sample_info_t)", size_of::<SampleInfo>()),
        (
            "sizeof (dds_requested_incompatible_qos_status_t)",
            size_of::<IncompatibleStatus>(),
        ),
        ("sizeof (struct ddsi_sertype_ops)", size_of::<SertypeOps>()),
        ("sizeof (struct ddsi_serdata_ops)", size_of::<SerdataOps>()),
        ("sizeof (ddsrt_iovec_t)", size_of::<IoVec>()),
        (
            "offsetof (struct ddsi_sertype, serdata_basehash)",
            SERTYPE_BASEHASH,
        ),
        (
            "offsetof (struct ddsi_sertype, type_name)",
            SERTYPE_TYPE_NAME,
        ),
        ("offsetof (struct ddsi_serdata, hash)", SERDATA_HASH),
        ("offsetof (struct ddsi_serdata, refc)", SERDATA_REFC),
        ("offsetof (struct ddsi_serdata, type)", SERDATA_TYPE),
        (
            "offsetof (dds_sample_info_t, source_timestamp)",
            offset_of!(SampleInfo, source_timestamp),
        ),
        (
            "offsetof (dds_sample_info_t, publication_handle)",
            offset_of!(SampleInfo, publication_handle),
        ),
        (
            "offsetof (struct ddsi_serdata_ops, get_keyhash)",
            offset_of!(SerdataOps, get_keyhash),
        ),
        (
            "offsetof (struct ddsi_sertype_ops, serialize_into)",
            offset_of!(SertypeOps, serialize_into),
        ),
        ("offsetof (struct nn_rdata, min)", offset_of!(RData, min)),
        (
            "offsetof (struct nn_rdata, payload_zoff)",
            offset_of!(RData, payload_zoff),
        ),
    ]
}
/// `enum ddsi_serdata_kind`: `SDK_KEY`.
const SDK_KEY: c_int = 1;
/// The CDR little-endian encapsulation header (and what a key-only sample carries).
const CDR_LE: [u8; 4] = [0, 1, 0, 0];

/// Our sertype: Cyclone's struct, then nothing of ours (every raw type is alike).
#[repr(C, align(8))]
struct RawType {
    c: [u8; SERTYPE_SIZE],
}

/// Our serdata: Cyclone's struct, then the CDR bytes (encapsulation header included).
#[repr(C, align(8))]
struct RawData {
    c: [u8; SERDATA_SIZE],
    bytes: Vec<u8>,
}

/// What a write hands Cyclone as "the sample": a borrowed byte string.
#[repr(C)]
struct RawSample {
    ptr: *const u8,
    len: usize,
}

fn lib() -> Result<&'static Lib, CycloneError> {
    static LIB: OnceLock<Result<Lib, CycloneError>> = OnceLock::new();
    LIB.get_or_init(load).as_ref().map_err(Clone::clone)
}

/// The library names tried, in order: `COPLAN_DDSC` if set, then Debian 12's.
fn candidates() -> Vec<String> {
    match std::env::var("COPLAN_DDSC") {
        Ok(p) if !p.is_empty() => vec![p],
        _ => vec![
            "libddsc.so.0debian".into(),
            "libddsc.so.0".into(),
            "/usr/lib/x86_64-linux-gnu/libddsc.so.0debian".into(),
        ],
    }
}

/// A symbol's address as the function pointer type `F`.
///
/// # Safety
/// `F` is an `extern "C"` function pointer type matching the symbol's C signature.
unsafe fn fn_ptr<F: Copy>(p: *mut c_void) -> F {
    assert_eq!(std::mem::size_of::<F>(), std::mem::size_of::<*mut c_void>());
    std::mem::transmute_copy(&p)
}

/// The library opened: the first of [`candidates`] that `dlopen` finds.
fn open_library() -> Result<*mut c_void, CycloneError> {
    let mut handle = std::ptr::null_mut();
    let mut tried = Vec::new();
    for name in candidates() {
        let c = CString::new(name.clone()).map_err(|_| CycloneError(format!("bad name {name}")))?;
        // SAFETY: dlopen of a library by name; the handle is kept for the process's life.
        handle = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if !handle.is_null() {
            break;
        }
        tried.push(name);
    }
    if handle.is_null() {
        return Err(CycloneError(format!(
            "Cyclone DDS 0.10 (libddsc) is not installed: tried {}; install Debian's \
             libddsc0debian (apt install libddsc0debian) or set COPLAN_DDSC to its path",
            tried.join(", ")
        )));
    }
    Ok(handle)
}

fn load() -> Result<Lib, CycloneError> {
    let handle = open_library()?;
    let sym = |name: &str| -> Result<*mut c_void, CycloneError> {
        let c = CString::new(name).expect("symbol names have no NUL");
        // SAFETY: dlsym on a live handle.
        let p = unsafe { libc::dlsym(handle, c.as_ptr()) };
        if p.is_null() {
            Err(CycloneError(format!(
                "libddsc has no {name}: only Cyclone DDS 0.10 is supported"
            )))
        } else {
            Ok(p)
        }
    };
    // 0.10 built with shared memory has `ddsi_serdata_from_iox` (and so the layouts above);
    // 0.11 replaced it and added `dds_get_entity_sertype`. Anything else is another layout.
    if sym("dds_get_entity_sertype").is_ok() || sym("ddsi_serdata_from_iox").is_err() {
        return Err(CycloneError(
            "this libddsc is not Cyclone DDS 0.10, the only version supported".into(),
        ));
    }
    macro_rules! f {
        ($name:literal) => {
            // SAFETY: the symbol is the named C function, whose signature the field mirrors
            // (libddsc 0.10's dds.h).
            unsafe { fn_ptr(sym($name)?) }
        };
    }
    Ok(Lib {
        create_domain: f!("dds_create_domain"),
        create_participant: f!("dds_create_participant"),
        create_topic_sertype: f!("dds_create_topic_sertype"),
        create_writer: f!("dds_create_writer"),
        create_reader: f!("dds_create_reader"),
        write_ts: f!("dds_write_ts"),
        wait_for_acks: f!("dds_wait_for_acks"),
        takecdr: f!("dds_takecdr"),
        delete: f!("dds_delete"),
        get_guid: f!("dds_get_guid"),
        requested_incompatible: f!("dds_get_requested_incompatible_qos_status"),
        offered_incompatible: f!("dds_get_offered_incompatible_qos_status"),
        create_qos: f!("dds_create_qos"),
        delete_qos: f!("dds_delete_qos"),
        qset_reliability: f!("dds_qset_reliability"),
        qset_durability: f!("dds_qset_durability"),
        qset_history: f!("dds_qset_history"),
        qset_durability_service: f!("dds_qset_durability_service"),
        qset_lifespan: f!("dds_qset_lifespan"),
        create_listener: f!("dds_create_listener"),
        delete_listener: f!("dds_delete_listener"),
        lset_data_available: f!("dds_lset_data_available"),
        sertype_init: f!("ddsi_sertype_init"),
        sertype_fini: f!("ddsi_sertype_fini"),
        serdata_init: f!("ddsi_serdata_init"),
        serdata_unref: f!("ddsi_serdata_unref"),
        sertype_ops: sertype_ops(sym("ddsi_sertype_v0")?),
        serdata_ops: serdata_ops(),
    })
}

/// The sertype operations table: our callbacks, under the library's `version` tag.
fn sertype_ops(version: *mut c_void) -> SertypeOps {
    SertypeOps {
        version,
        arg: std::ptr::null_mut(),
        free: st_free,
        zero_samples: st_zero_samples,
        realloc_samples: st_realloc_samples,
        free_samples: st_free_samples,
        equal: st_equal,
        hash: st_hash,
        type_id: std::ptr::null(),
        type_map: std::ptr::null(),
        type_info: std::ptr::null(),
        derive_sertype: std::ptr::null(),
        get_serialized_size: st_get_serialized_size,
        serialize_into: st_serialize_into,
    }
}

/// The serdata operations table: our callbacks.
fn serdata_ops() -> SerdataOps {
    SerdataOps {
        eqkey: sd_eqkey,
        get_size: sd_get_size,
        from_ser: sd_from_ser,
        from_ser_iov: sd_from_ser_iov,
        from_keyhash: sd_from_keyhash,
        from_sample: sd_from_sample,
        to_ser: sd_to_ser,
        to_ser_ref: sd_to_ser_ref,
        to_ser_unref: sd_to_ser_unref,
        to_sample: sd_to_sample,
        to_untyped: sd_to_untyped,
        untyped_to_sample: sd_untyped_to_sample,
        free: sd_free,
        print: sd_print,
        get_keyhash: sd_get_keyhash,
        get_sample_size: std::ptr::null(),
        from_iox_buffer: std::ptr::null(),
    }
}

/// Whether every network interface that is up with an address is a loopback one (then only
/// this carrier can connect). Read with `getifaddrs`, which sees the current network namespace
/// (`/sys/class/net` shows the namespace sysfs was mounted in).
pub fn only_loopback_up() -> bool {
    let mut head: *mut libc::ifaddrs = std::ptr::null_mut();
    // SAFETY: getifaddrs fills a list we walk read-only and free with freeifaddrs.
    unsafe {
        if libc::getifaddrs(&mut head) != 0 {
            return false;
        }
        let mut other = false;
        let mut p = head;
        while !p.is_null() {
            let a = &*p;
            let up = a.ifa_flags & libc::IFF_UP as u32 != 0;
            let lo = a.ifa_flags & libc::IFF_LOOPBACK as u32 != 0;
            let ip = !a.ifa_addr.is_null()
                && matches!(
                    i32::from((*a.ifa_addr).sa_family),
                    libc::AF_INET | libc::AF_INET6
                );
            if up && !lo && ip {
                other = true;
            }
            p = a.ifa_next;
        }
        libc::freeifaddrs(head);
        !other
    }
}

/// Whether Cyclone DDS can be loaded here (and why not).
pub fn available() -> Result<(), CycloneError> {
    lib().map(|_| ())
}

// ---- the raw type's operations (called by Cyclone) ----

/// The type name a sertype was made with.
///
/// # Safety
/// `tp` is one of our [`RawType`]s, initialised.
unsafe fn type_name<'a>(tp: *const c_void) -> &'a [u8] {
    let p = *(tp.cast::<u8>().add(SERTYPE_TYPE_NAME) as *const *const c_char);
    if p.is_null() {
        &[]
    } else {
        CStr::from_ptr(p).to_bytes()
    }
}

unsafe extern "C" fn st_free(tp: *mut c_void) {
    if let Ok(l) = lib() {
        (l.sertype_fini)(tp);
    }
    drop(Box::from_raw(tp.cast::<RawType>()));
}

unsafe extern "C" fn st_zero_samples(_tp: *const c_void, samples: *mut c_void, count: usize) {
    std::ptr::write_bytes(samples.cast::<RawSample>(), 0, count);
}

unsafe extern "C" fn st_realloc_samples(
    ptrs: *mut *mut c_void,
    _tp: *const c_void,
    old: *mut c_void,
    _oldcount: usize,
    count: usize,
) {
    let size = std::mem::size_of::<RawSample>() * count.max(1);
    let new = libc::realloc(old, size).cast::<RawSample>();
    for i in 0..count {
        *ptrs.add(i) = new.add(i).cast();
    }
}

unsafe extern "C" fn st_free_samples(
    _tp: *const c_void,
    ptrs: *mut *mut c_void,
    count: usize,
    op: u32,
) {
    // The samples own nothing; with DDS_FREE_ALL_BIT (4) the array itself goes.
    if count > 0 && op & 4 != 0 {
        libc::free(*ptrs);
    }
}

unsafe extern "C" fn st_equal(a: *const c_void, b: *const c_void) -> bool {
    type_name(a) == type_name(b)
}

unsafe extern "C" fn st_hash(tp: *const c_void) -> u32 {
    // FNV-1a of the type name.
    type_name(tp).iter().fold(0x811c_9dc5u32, |h, &b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

unsafe extern "C" fn st_get_serialized_size(_tp: *const c_void, sample: *const c_void) -> usize {
    (*sample.cast::<RawSample>()).len
}

unsafe extern "C" fn st_serialize_into(
    _tp: *const c_void,
    sample: *const c_void,
    dst: *mut c_void,
    size: usize,
) -> bool {
    let s = &*sample.cast::<RawSample>();
    if s.len > size {
        return false;
    }
    std::ptr::copy_nonoverlapping(s.ptr, dst.cast::<u8>(), s.len);
    true
}

// ---- the raw data's operations ----

/// A new serdata of `tp` and `kind` holding `bytes` (a key-only one holds just the header).
///
/// # Safety
/// `tp` is a registered [`RawType`] (or null for an untyped key).
unsafe fn new_data(tp: *const c_void, kind: c_int, bytes: Vec<u8>) -> *mut c_void {
    let Ok(l) = lib() else {
        return std::ptr::null_mut();
    };
    let d = Box::into_raw(Box::new(RawData {
        c: [0; SERDATA_SIZE],
        bytes,
    }));
    (l.serdata_init)(d.cast(), tp, kind);
    // Keyless: every sample is the one instance, so every hash is the type's base hash.
    if !tp.is_null() {
        let base = *(tp.cast::<u8>().add(SERTYPE_BASEHASH) as *const u32);
        *(d.cast::<u8>().add(SERDATA_HASH) as *mut u32) = base;
    }
    d.cast()
}

unsafe fn bytes<'a>(d: *const c_void) -> &'a [u8] {
    &(*d.cast::<RawData>()).bytes
}

unsafe extern "C" fn sd_eqkey(_a: *const c_void, _b: *const c_void) -> bool {
    true
}

unsafe extern "C" fn sd_get_size(d: *const c_void) -> u32 {
    u32::try_from(bytes(d).len()).unwrap_or(u32::MAX)
}

unsafe extern "C" fn sd_from_ser(
    tp: *const c_void,
    kind: c_int,
    mut frag: *const RData,
    size: usize,
) -> *mut c_void {
    // The fragments of one sample, in order, possibly overlapping: copy each new byte once.
    let mut out = Vec::with_capacity(size);
    let mut off = 0u32;
    while !frag.is_null() {
        let f = &*frag;
        if f.maxp1 > off {
            let payload = f.rmsg.add(RMSG_SIZE + usize::from(f.payload_zoff));
            let src = payload.add((off - f.min) as usize);
            out.extend_from_slice(std::slice::from_raw_parts(src, (f.maxp1 - off) as usize));
            off = f.maxp1;
        }
        frag = f.nextfrag;
    }
    out.truncate(size);
    new_data(tp, kind, out)
}

unsafe extern "C" fn sd_from_ser_iov(
    tp: *const c_void,
    kind: c_int,
    niov: usize,
    iov: *const IoVec,
    size: usize,
) -> *mut c_void {
    let mut out = Vec::with_capacity(size);
    for i in 0..niov {
        let v = &*iov.add(i);
        out.extend_from_slice(std::slice::from_raw_parts(v.base.cast::<u8>(), v.len));
    }
    out.truncate(size);
    new_data(tp, kind, out)
}

unsafe extern "C" fn sd_from_keyhash(tp: *const c_void, _keyhash: *const c_void) -> *mut c_void {
    new_data(tp, SDK_KEY, CDR_LE.to_vec())
}

unsafe extern "C" fn sd_from_sample(
    tp: *const c_void,
    kind: c_int,
    sample: *const c_void,
) -> *mut c_void {
    let s = &*sample.cast::<RawSample>();
    let b = if kind == SDK_KEY || s.ptr.is_null() {
        CDR_LE.to_vec()
    } else {
        std::slice::from_raw_parts(s.ptr, s.len).to_vec()
    };
    new_data(tp, kind, b)
}

unsafe extern "C" fn sd_to_ser(d: *const c_void, off: usize, sz: usize, buf: *mut c_void) {
    let b = bytes(d);
    let end = (off + sz).min(b.len());
    if off < end {
        std::ptr::copy_nonoverlapping(b.as_ptr().add(off), buf.cast::<u8>(), end - off);
    }
}

unsafe extern "C" fn sd_to_ser_ref(
    d: *const c_void,
    off: usize,
    sz: usize,
    r: *mut IoVec,
) -> *mut c_void {
    let b = bytes(d);
    let off = off.min(b.len());
    (*r).base = b.as_ptr().add(off) as *mut c_void;
    (*r).len = sz.min(b.len() - off);
    // A counted reference: the refcount is an atomic.
    (*(d.cast::<u8>().add(SERDATA_REFC) as *const AtomicU32)).fetch_add(1, Ordering::AcqRel);
    d as *mut c_void
}

unsafe extern "C" fn sd_to_ser_unref(d: *mut c_void, _r: *const IoVec) {
    if let Ok(l) = lib() {
        (l.serdata_unref)(d);
    }
}

unsafe extern "C" fn sd_to_sample(
    _d: *const c_void,
    _sample: *mut c_void,
    _bufptr: *mut *mut c_void,
    _buflim: *mut c_void,
) -> bool {
    // Samples are taken as serdata (`dds_takecdr`), never converted.
    false
}

unsafe extern "C" fn sd_to_untyped(d: *const c_void) -> *mut c_void {
    let tp = *(d.cast::<u8>().add(SERDATA_TYPE) as *const *const c_void);
    let u = new_data(tp, SDK_KEY, CDR_LE.to_vec());
    if !u.is_null() {
        // An untyped serdata has no type.
        *(u.cast::<u8>().add(SERDATA_TYPE) as *mut *const c_void) = std::ptr::null();
    }
    u
}

unsafe extern "C" fn sd_untyped_to_sample(
    _tp: *const c_void,
    _d: *const c_void,
    _sample: *mut c_void,
    _bufptr: *mut *mut c_void,
    _buflim: *mut c_void,
) -> bool {
    true
}

unsafe extern "C" fn sd_free(d: *mut c_void) {
    drop(Box::from_raw(d.cast::<RawData>()));
}

unsafe extern "C" fn sd_print(
    _tp: *const c_void,
    d: *const c_void,
    buf: *mut c_char,
    size: usize,
) -> usize {
    let s = format!("{} bytes of CDR", bytes(d).len());
    let n = s.len().min(size.saturating_sub(1));
    if size > 0 {
        std::ptr::copy_nonoverlapping(s.as_ptr(), buf.cast::<u8>(), n);
        *buf.add(n) = 0;
    }
    n
}

unsafe extern "C" fn sd_get_keyhash(_d: *const c_void, buf: *mut u8, _force_md5: bool) {
    std::ptr::write_bytes(buf, 0, 16);
}

// ---- entities ----

/// The wake-up of a reader's poll token: set from Cyclone's listener thread, cleared before a
/// drain.
pub struct Notify {
    set: mio::SetReadiness,
}

unsafe extern "C" fn on_data_available(_reader: Entity, arg: *mut c_void) {
    if !arg.is_null() {
        let n = &*arg.cast::<Notify>();
        let _ = n.set.set_readiness(mio::Ready::readable());
    }
}

/// One DDS participant on Cyclone.
pub struct Participant {
    handle: Entity,
    /// Each topic is created once (with the first endpoint's QoS; Cyclone refuses a second
    /// topic of the same name with another QoS), its readers and writers then share it.
    topics: std::cell::RefCell<std::collections::BTreeMap<String, Entity>>,
}

impl Participant {
    /// Joins `domain` with Cyclone's XML `config` (see [`localhost_config`]); `None`: Cyclone's
    /// own configuration (its defaults, or the file `CYCLONEDDS_URI` names).
    pub fn new(domain: u32, config: Option<&str>) -> Result<Participant, CycloneError> {
        let l = lib()?;
        // SAFETY: plain calls into libddsc with valid arguments.
        unsafe {
            if let Some(config) = config {
                let xml =
                    CString::new(config).map_err(|_| CycloneError("config has a NUL".into()))?;
                let d = (l.create_domain)(domain, xml.as_ptr());
                // An existing domain (a second participant in this process) is fine.
                if d < 0 && d != -4 {
                    return Err(err(&format!("creating domain {domain}"), d));
                }
            }
            let p = (l.create_participant)(domain, std::ptr::null(), std::ptr::null());
            if p < 0 {
                return Err(err(&format!("joining domain {domain}"), p));
            }
            Ok(Participant {
                handle: p,
                topics: Default::default(),
            })
        }
    }

    /// The participant's GUID (for `ros_discovery_info`).
    pub fn guid(&self) -> [u8; 16] {
        guid(self.handle)
    }

    fn topic(&self, name: &str, type_name: &str, qos: Qos) -> Result<Entity, CycloneError> {
        if let Some(&t) = self.topics.borrow().get(name) {
            return Ok(t);
        }
        let t = self.new_topic(name, type_name, qos)?;
        self.topics.borrow_mut().insert(name.to_string(), t);
        Ok(t)
    }

    fn new_topic(&self, name: &str, type_name: &str, qos: Qos) -> Result<Entity, CycloneError> {
        let l = lib()?;
        let cname = CString::new(name).map_err(|_| CycloneError("topic name has a NUL".into()))?;
        let ctype =
            CString::new(type_name).map_err(|_| CycloneError("type name has a NUL".into()))?;
        // SAFETY: a zeroed RawType initialised by Cyclone's own ddsi_sertype_init with our ops
        // tables (which live as long as the process: they are in the static library table).
        unsafe {
            let tp = Box::into_raw(Box::new(RawType {
                c: [0; SERTYPE_SIZE],
            }));
            (l.sertype_init)(
                tp.cast(),
                ctype.as_ptr(),
                (&l.sertype_ops as *const SertypeOps).cast(),
                (&l.serdata_ops as *const SerdataOps).cast(),
                true,
            );
            let mut st = tp.cast::<c_void>();
            let q = make_qos(l, qos);
            let t = (l.create_topic_sertype)(
                self.handle,
                cname.as_ptr(),
                &mut st,
                q,
                std::ptr::null(),
                std::ptr::null(),
            );
            (l.delete_qos)(q);
            if t < 0 {
                return Err(err(
                    &format!("creating topic {name} ({type_name}, {qos:?})"),
                    t,
                ));
            }
            Ok(t)
        }
    }

    /// A writer on DDS topic `name` of DDS type `type_name`.
    pub fn writer(&self, name: &str, type_name: &str, qos: Qos) -> Result<Writer, CycloneError> {
        let l = lib()?;
        let t = self.topic(name, type_name, qos)?;
        // SAFETY: valid entities and a QoS we own.
        unsafe {
            let q = make_qos(l, qos);
            let w = (l.create_writer)(self.handle, t, q, std::ptr::null());
            (l.delete_qos)(q);
            if w < 0 {
                return Err(err(&format!("creating a writer on {name}"), w));
            }
            Ok(Writer { handle: w })
        }
    }

    /// A reader on DDS topic `name`, waking `set` when data arrives.
    pub fn reader(
        &self,
        name: &str,
        type_name: &str,
        qos: Qos,
        set: mio::SetReadiness,
    ) -> Result<Reader, CycloneError> {
        let l = lib()?;
        let t = self.topic(name, type_name, qos)?;
        let notify = Box::into_raw(Box::new(Notify { set }));
        // SAFETY: the listener's argument outlives the reader (freed after dds_delete).
        unsafe {
            let listener = (l.create_listener)(notify.cast());
            (l.lset_data_available)(listener, on_data_available);
            let q = make_qos(l, qos);
            let r = (l.create_reader)(self.handle, t, q, listener);
            (l.delete_qos)(q);
            (l.delete_listener)(listener);
            if r < 0 {
                drop(Box::from_raw(notify));
                return Err(err(&format!("subscribing to {name}"), r));
            }
            Ok(Reader { handle: r, notify })
        }
    }
}

impl Drop for Participant {
    fn drop(&mut self) {
        if let Ok(l) = lib() {
            // SAFETY: deleting our own entity (and its children).
            unsafe {
                (l.delete)(self.handle);
            }
        }
    }
}

fn guid(e: Entity) -> [u8; 16] {
    let mut g = [0u8; 16];
    if let Ok(l) = lib() {
        // SAFETY: writes 16 bytes into `g`.
        unsafe {
            (l.get_guid)(e, &mut g);
        }
    }
    g
}

/// # Safety
/// `l` is the loaded library; the caller deletes the QoS.
unsafe fn make_qos(l: &Lib, q: Qos) -> *mut c_void {
    let qos = (l.create_qos)();
    (l.qset_reliability)(qos, c_int::from(q.reliable), 100_000_000);
    (l.qset_durability)(qos, c_int::from(q.transient_local));
    (l.qset_history)(qos, 0, q.depth.max(1));
    if q.transient_local {
        // What a late joiner gets is the durability service's history, whose depth is 1 unless
        // set (rmw_cyclonedds sets it the same way): keep-last `depth`, no other limit.
        (l.qset_durability_service)(qos, 0, 0, q.depth.max(1), -1, -1, -1);
    }
    if let Some(ns) = q.lifespan_ns {
        (l.qset_lifespan)(qos, ns);
    }
    qos
}

/// The DDS QoS policy named by a Cyclone policy id.
fn policy_name(id: u32) -> String {
    match id {
        2 => "Durability".into(),
        4 => "Deadline".into(),
        5 => "LatencyBudget".into(),
        6 => "Ownership".into(),
        8 => "Liveliness".into(),
        10 => "Partition".into(),
        11 => "Reliability".into(),
        12 => "DestinationOrder".into(),
        13 => "History".into(),
        other => format!("policy {other}"),
    }
}

/// A writer of CDR byte strings.
pub struct Writer {
    handle: Entity,
}

impl Writer {
    /// Waits up to `timeout_ns` until every matched reliable reader has acknowledged what was
    /// written: whether they all did.
    pub fn wait_for_acks(&self, timeout_ns: i64) -> bool {
        let Ok(l) = lib() else {
            return false;
        };
        // SAFETY: our own writer.
        unsafe { (l.wait_for_acks)(self.handle, timeout_ns) == 0 }
    }

    /// Writes one sample: `cdr` is the encoding with its encapsulation header; `stamp_ns` the
    /// source timestamp (nanoseconds since the epoch).
    pub fn write(&self, cdr: &[u8], stamp_ns: i64) -> Result<(), CycloneError> {
        let l = lib()?;
        let s = RawSample {
            ptr: cdr.as_ptr(),
            len: cdr.len(),
        };
        // SAFETY: Cyclone copies the bytes in from_sample before returning.
        let rc = unsafe { (l.write_ts)(self.handle, (&s as *const RawSample).cast(), stamp_ns) };
        if rc < 0 {
            return Err(err("writing", rc));
        }
        Ok(())
    }

    /// The writer's GUID.
    pub fn guid(&self) -> [u8; 16] {
        guid(self.handle)
    }

    /// Subscribers refused for an incompatible QoS since the last call: the policy's name.
    pub fn incompatible(&self) -> Option<String> {
        let l = lib().ok()?;
        let mut st = IncompatibleStatus::default();
        // SAFETY: fills `st`.
        let rc = unsafe { (l.offered_incompatible)(self.handle, &mut st) };
        (rc >= 0 && st.total_count_change > 0).then(|| policy_name(st.last_policy_id))
    }
}

/// One sample taken: the CDR bytes (header included), the writer and its source timestamp.
pub struct Sample {
    /// The CDR encoding with its encapsulation header; empty for a sample longer than
    /// `coplan_record::cdr::MAX_SAMPLE`, which is not copied (see `len`).
    pub cdr: Vec<u8>,
    /// The sample's length in bytes.
    pub len: usize,
    /// The writer's instance handle (unique per matched writer).
    pub writer: u64,
    /// Source timestamp, nanoseconds.
    pub stamp_ns: i64,
}

/// A reader of CDR byte strings.
pub struct Reader {
    handle: Entity,
    notify: *mut Notify,
}

impl Reader {
    /// Takes up to `max` waiting samples (clearing the wake-up first, so data arriving during
    /// the take wakes the poll again).
    pub fn take(&self, max: usize) -> Vec<Sample> {
        let Ok(l) = lib() else {
            return Vec::new();
        };
        // SAFETY: `notify` lives until drop.
        unsafe {
            let _ = (*self.notify).set.set_readiness(mio::Ready::empty());
        }
        let mut out = Vec::new();
        const BATCH: usize = 64;
        while out.len() < max {
            let mut bufs = [std::ptr::null_mut::<c_void>(); BATCH];
            // SAFETY: SampleInfo is plain data; zeroed is a valid value.
            let mut infos: [SampleInfo; BATCH] = unsafe { std::mem::zeroed() };
            // SAFETY: arrays of BATCH entries.
            let n = unsafe {
                (l.takecdr)(
                    self.handle,
                    bufs.as_mut_ptr(),
                    BATCH as u32,
                    infos.as_mut_ptr(),
                    0,
                )
            };
            if n <= 0 {
                break;
            }
            for i in 0..n as usize {
                // SAFETY: each serdata taken is ours (made by our from_ser / from_sample) and
                // holds one reference we drop here.
                unsafe {
                    if infos[i].valid_data {
                        let b = bytes(bufs[i]);
                        // Nothing reads a sample beyond the largest one may be: not copied.
                        let cdr = match b.len() <= coplan_record::cdr::MAX_SAMPLE {
                            true => b.to_vec(),
                            false => Vec::new(),
                        };
                        out.push(Sample {
                            cdr,
                            len: b.len(),
                            writer: infos[i].publication_handle,
                            stamp_ns: infos[i].source_timestamp,
                        });
                    }
                    (l.serdata_unref)(bufs[i]);
                }
            }
            if (n as usize) < BATCH {
                break;
            }
        }
        out
    }

    /// The reader's GUID.
    pub fn guid(&self) -> [u8; 16] {
        guid(self.handle)
    }

    /// Publishers refused for an incompatible QoS since the last call: the policy's name.
    pub fn incompatible(&self) -> Option<String> {
        let l = lib().ok()?;
        let mut st = IncompatibleStatus::default();
        // SAFETY: fills `st`.
        let rc = unsafe { (l.requested_incompatible)(self.handle, &mut st) };
        (rc >= 0 && st.total_count_change > 0).then(|| policy_name(st.last_policy_id))
    }
}

impl Drop for Reader {
    fn drop(&mut self) {
        if let Ok(l) = lib() {
            // SAFETY: the reader is deleted (no more callbacks) before its listener argument.
            unsafe {
                (l.delete)(self.handle);
                drop(Box::from_raw(self.notify));
            }
        }
    }
}

/// Cyclone's configuration for loopback only, the way rmw_cyclonedds does
/// `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`: the `lo` interface, no multicast, participant
/// indices from 0 (the well-known unicast ports) and localhost as the peer, so it finds Fast
/// DDS's and Cyclone's localhost participants; `peers: false` (discovery OFF) finds none.
pub fn localhost_config(peers: bool) -> String {
    format!(
        "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>\
         </Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>\
         <ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32\
         </MaxAutoParticipantIndex>{}</Discovery></Domain></CycloneDDS>",
        if peers {
            "<Peers><Peer address=\"localhost\"/></Peers>"
        } else {
            ""
        }
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use std::process::Command;

    /// The C program that prints each of [`super::assumed_layout`]'s expressions, one a line,
    /// as the installed headers compute them, after the headers' version.
    fn probe_source() -> String {
        let mut c = String::from(
            "#include <stdio.h>\n#include <stddef.h>\n#include \"dds/dds.h\"\n\
             #include \"dds/version.h\"\n#include \"dds/ddsrt/iovec.h\"\n\
             #include \"dds/ddsi/ddsi_sertype.h\"\n#include \"dds/ddsi/ddsi_serdata.h\"\n\
             #include \"dds/ddsi/q_radmin.h\"\nint main(void) {\n  puts(DDS_VERSION);\n",
        );
        for (expr, _) in super::assumed_layout() {
            c += &format!("  printf(\"%zu\\n\", (size_t) ({expr}));\n");
        }
        c + "  return 0;\n}\n"
    }

    /// The hand-measured layouts are Cyclone 0.10's: compiled against the installed headers
    /// (Debian's `cyclonedds-dev`, the same version as `libddsc0debian`), every size and offset
    /// this module uses comes out the same.
    #[test]
    #[ignore = "needs a C compiler and Cyclone DDS 0.10's headers (Debian's cyclonedds-dev): run scripts/test"]
    fn layouts_match_the_installed_cyclone_headers() {
        let dir =
            std::env::temp_dir().join(format!("coplan-cyclone-layout-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (src, exe) = (dir.join("probe.c"), dir.join("probe"));
        std::fs::write(&src, probe_source()).unwrap();
        let cc = Command::new("cc").arg(&src).arg("-o").arg(&exe).output();
        let cc = cc.expect("no C compiler (`cc`): scripts/test installs gcc");
        assert!(
            cc.status.success(),
            "the probe does not compile against the installed headers (scripts/test installs \
             cyclonedds-dev):\n{}",
            String::from_utf8_lossy(&cc.stderr)
        );
        let out = Command::new(&exe).output().unwrap();
        std::fs::remove_dir_all(&dir).ok();
        let text = String::from_utf8(out.stdout).unwrap();
        let mut lines = text.lines();
        let version = lines.next().unwrap_or_default();
        assert!(
            version.starts_with("0.10."),
            "the headers are Cyclone {version}, not 0.10"
        );
        let mismatches: Vec<String> = super::assumed_layout()
            .into_iter()
            .zip(lines)
            .filter(|((_, ours), theirs)| theirs.parse::<usize>().ok() != Some(*ours))
            .map(|((expr, ours), theirs)| {
                format!("{expr}: we assume {ours}, the headers say {theirs}")
            })
            .collect();
        assert!(mismatches.is_empty(), "Cyclone {version}: {mismatches:#?}");
        assert_eq!(text.lines().count(), super::assumed_layout().len() + 1);
    }
}
