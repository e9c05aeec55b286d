//! ROS 2 services over DDS, on both carriers: a service `/a/b` is a request topic
//! `rq/a/bRequest` and a reply topic `rr/a/bReply` (reliable, volatile, depth 10: rmw's
//! service QoS), of types `<pkg>::srv::dds_::<Srv>_Request_` and `…_Response_`.
//!
//! What differs is how a reply names the request it answers. rmw_fastrtps (rclpy's default
//! RMW) and RustDDS use the DDS-RPC "enhanced" mapping: the request's own sample identity (its
//! writer's GUID and sequence number) goes back in the reply's `related_sample_identity` inline
//! QoS, and the payload is the bare response. rmw_cyclonedds puts a 16-byte header (the
//! client's id and a sequence number) in front of the request's CDR payload, after the
//! encapsulation header, and expects it in front of the reply's: Cyclone DDS's API has no
//! inline QoS. So on RustDDS a reply carries the request's sample identity, and on Cyclone it
//! carries the request's header back.
//!
//! A reply is written only once its requester's reply reader is matched (a reliable volatile
//! writer drops samples for readers it has not discovered yet, and a client may ask as soon
//! as it has discovered our request reader): on RustDDS it waits, at most [`REPLY_WAIT`], for a
//! matched reader of the requester's participant.

use std::time::{Duration, Instant};

use coplan_record::cdr;
use rustdds::no_key::{DataWriter, SimpleDataReader};
use rustdds::rpc::SampleIdentity;
use rustdds::{
    CDRDeserializerAdapter, DataWriterStatus, RTPSEntity, StatusEvented, Timestamp,
    WriteOptionsBuilder,
};

use crate::config::{Durability, Reliability, TopicQos};
use crate::cyclone;
use crate::msg::RosType;
use crate::transport::{cyclone_qos, now_ns, CdrAdapter, Dds, Ros};
use crate::RosError;

/// How long a reply waits for its requester's reply reader to be matched. Under lost datagrams
/// that match can take several seconds (discovery is repaired by 1–3 s heartbeats), and a
/// `ros2 param` call waits for its reply.
pub const REPLY_WAIT: Duration = Duration::from_secs(10);

/// Most replies held for unmatched requesters: beyond it the oldest is dropped and counted, so
/// a flood of requests from a peer that never matches cannot grow the node's memory.
pub const MAX_PENDING: usize = 256;

/// The largest reply (CDR, encapsulation header included) sent on RustDDS. RustDDS 0.11.8 sends
/// a sample unfragmented up to 1024 bytes (its writers' fixed `data_max_size_serialized`); a
/// larger one goes out as DATA_FRAGs, and RustDDS writes a DATA_FRAG's inline QoS, which carries
/// the reply's `related_sample_identity`, as a Rust `Option` (a tag byte in front of the
/// parameter list), so no peer reads those fragments as the answer to its request. Such a reply
/// is not sent, and the node says so. (The Cyclone carrier has no such limit.)
pub const RUSTDDS_MAX_REPLY: usize = 1024;

/// How often a service says it left replies unsent (with their number since it last said so).
const UNSENT_EVERY: Duration = Duration::from_secs(1);

/// The length of rmw_cyclonedds's request header: the client's id (u64), a sequence number
/// (i64).
const CYCLONE_HEADER: usize = 16;

/// Which request a reply answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RequestId {
    /// The request sample's identity (RustDDS, for the enhanced mapping).
    Identity(SampleIdentity),
    /// rmw_cyclonedds's header, sent back as it came.
    Header([u8; CYCLONE_HEADER]),
}

enum Requests<Q: RosType + 'static> {
    RustDds(Box<SimpleDataReader<Q, CDRDeserializerAdapter<Q>>>),
    /// The registration is held so the reader's data-available callback has a live target;
    /// requests are taken at the node's tick.
    Cyclone(cyclone::Reader, #[allow(dead_code)] mio::Registration),
}

enum Replies<R: RosType> {
    RustDds(Box<DataWriter<R, CdrAdapter<R>>>),
    Cyclone(cyclone::Writer),
}

/// The server side of one service: requests of type `Q`, replies of type `R`.
pub struct Service<Q: RosType + 'static, R: RosType + 'static> {
    name: String,
    requests: Requests<Q>,
    replies: Replies<R>,
    /// Replies waiting for their requester's reader (RustDDS), with when they were made.
    pending: Vec<(SampleIdentity, R, Instant)>,
    /// Requests that did not decode, and the last reason.
    dropped: (u64, String),
    /// The participants of the reply readers matched (RustDDS), from the writer's statuses.
    matched: Vec<[u8; 12]>,
    /// Replies too large to send ([`RUSTDDS_MAX_REPLY`]) since the node last said so, the
    /// largest one's size, and when it last said so.
    unsent: (u64, usize, Option<Instant>),
    /// Replies dropped since the node last said so, because [`MAX_PENDING`] were held.
    overflow: u64,
}

/// rmw's service QoS on topic `name`.
fn service_qos(name: &str) -> TopicQos {
    TopicQos {
        name: name.to_string(),
        reliability: Reliability::Reliable,
        durability: Durability::Volatile,
        depth: 10,
    }
}

impl Ros {
    /// Serves service `name` (absolute, e.g. `/coplan/planner/get_parameters`).
    pub fn service<Q: RosType + 'static, R: RosType + 'static>(
        &mut self,
        name: &str,
    ) -> Result<Service<Q, R>, RosError> {
        let rq = format!("rq{name}Request");
        let rr = format!("rr{name}Reply");
        let t = service_qos(name);
        let serving = || format!("serving {name}");
        let (requests, replies, guids) = match self.dds() {
            Dds::RustDds {
                participant,
                publisher,
                subscriber,
                topics,
            } => {
                let qos = t.qos();
                let tq = Dds::rustdds_topic::<Q>(participant, topics, &rq, name, &qos)?;
                let tr = Dds::rustdds_topic::<R>(participant, topics, &rr, name, &qos)?;
                let r = subscriber
                    .create_simple_datareader_no_key::<Q, CDRDeserializerAdapter<Q>>(
                        &tq,
                        Some(qos.clone()),
                    )
                    .map_err(|e| RosError::dds(serving(), e))?;
                let w = publisher
                    .create_datawriter_no_key::<R, CdrAdapter<R>>(&tr, Some(qos))
                    .map_err(|e| RosError::dds(serving(), e))?;
                let guids = (r.guid().to_bytes(), w.guid().to_bytes());
                (
                    Requests::RustDds(Box::new(r)),
                    Replies::RustDds(Box::new(w)),
                    guids,
                )
            }
            Dds::Cyclone(p) => {
                let (registration, set) = mio::Registration::new2();
                let r = p
                    .reader(&rq, &Q::dds_type_name(), cyclone_qos(&t, None), set)
                    .map_err(|e| RosError::dds(serving(), e))?;
                let w = p
                    .writer(&rr, &R::dds_type_name(), cyclone_qos(&t, None))
                    .map_err(|e| RosError::dds(serving(), e))?;
                let guids = (r.guid(), w.guid());
                (
                    Requests::Cyclone(r, registration),
                    Replies::Cyclone(w),
                    guids,
                )
            }
        };
        self.add_endpoints(guids.0, guids.1);
        Ok(Service {
            name: name.to_string(),
            requests,
            replies,
            pending: Vec::new(),
            dropped: (0, String::new()),
            matched: Vec::new(),
            unsent: (0, 0, None),
            overflow: 0,
        })
    }
}

impl<Q: RosType + 'static, R: RosType + 'static> Service<Q, R> {
    /// The service's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Answers every waiting request with `handle`'s reply, and sends the replies whose
    /// requester is now matched. Returns the number of requests answered.
    pub fn serve(&mut self, handle: &mut dyn FnMut(Q) -> R) -> usize {
        let mut n = 0;
        for (id, q) in self.take() {
            n += 1;
            let r = handle(q);
            match id {
                RequestId::Identity(id) => {
                    // Sized now, not when sent: a reply RustDDS cannot send is never held (a
                    // request naming 500 000 parameters would otherwise hold tens of MB).
                    let size = cdr::encode(&r).map_or(0, |b| b.len());
                    if size > RUSTDDS_MAX_REPLY {
                        self.unsent.0 += 1;
                        self.unsent.1 = self.unsent.1.max(size);
                        continue;
                    }
                    if self.pending.len() >= MAX_PENDING {
                        self.pending.remove(0);
                        self.overflow += 1;
                    }
                    self.pending.push((id, r, Instant::now()));
                }
                RequestId::Header(h) => self.reply_cyclone(h, &r),
            }
        }
        self.flush();
        self.say_unsent();
        n
    }

    /// The requests waiting, at most 100 (a flood cannot starve the node).
    fn take(&mut self) -> Vec<(RequestId, Q)> {
        let mut out = Vec::new();
        match &self.requests {
            Requests::RustDds(r) => {
                r.drain_read_notifications();
                for _ in 0..100 {
                    match r.try_take_one() {
                        Ok(Some(s)) => {
                            let id = SampleIdentity {
                                writer_guid: s.writer_guid,
                                sequence_number: s.sequence_number,
                            };
                            out.push((RequestId::Identity(id), s.into_value()));
                        }
                        Ok(None) => break,
                        Err(e) => self.dropped = (self.dropped.0 + 1, format!("{e:?}")),
                    }
                }
            }
            Requests::Cyclone(r, _) => {
                for s in r.take(100) {
                    match split_header::<Q>(&s.cdr) {
                        Ok((h, q)) => out.push((RequestId::Header(h), q)),
                        Err(e) => self.dropped = (self.dropped.0 + 1, e),
                    }
                }
            }
        }
        out
    }

    /// Sends the RustDDS replies whose requester's reply reader is matched, and those that
    /// waited [`REPLY_WAIT`] (sent anyway, for a reader discovered at the last moment).
    fn flush(&mut self) {
        let Replies::RustDds(w) = &self.replies else {
            return;
        };
        while let Some(st) = w.try_recv_status() {
            if let DataWriterStatus::PublicationMatched {
                current, reader, ..
            } = st
            {
                match current.count_change() > 0 {
                    true => self.matched.push(prefix(reader)),
                    false => {
                        if let Some(i) = self.matched.iter().position(|p| *p == prefix(reader)) {
                            self.matched.swap_remove(i);
                        }
                    }
                }
            }
        }
        if self.pending.is_empty() {
            return;
        }
        let matched = &self.matched;
        let mut keep = Vec::new();
        for (id, r, since) in std::mem::take(&mut self.pending) {
            let ready = matched.contains(&prefix(id.writer_guid));
            if !ready && since.elapsed() < REPLY_WAIT {
                keep.push((id, r, since));
                continue;
            }
            let opts = WriteOptionsBuilder::new()
                .source_timestamp(Timestamp::now())
                .related_sample_identity(id)
                .build();
            if let Err(e) = w.write_with_options(r, opts) {
                eprintln!("coplan ros: replying on {}: {e}", self.name);
            }
        }
        self.pending = keep;
    }

    /// Says, at most once a second, how many requests did not decode and how many replies were
    /// too large to send or dropped.
    fn say_unsent(&mut self) {
        let (n, largest, said) = self.unsent;
        let quiet = n == 0 && self.overflow == 0 && self.dropped.0 == 0;
        if quiet || said.is_some_and(|t| t.elapsed() < UNSENT_EVERY) {
            return;
        }
        // A request that does not decode is a peer's bug or a hostile sender: said, not
        // answered (a reply to a request we cannot read would be a guess).
        let (bad, why) = std::mem::take(&mut self.dropped);
        if bad > 0 {
            eprintln!(
                "coplan ros: {}: {bad} request(s) did not decode and were not answered, the \
                 last: {why}",
                self.name
            );
        }
        if n > 0 {
            eprintln!(
                "coplan ros: {}: {n} reply(ies) not sent, the largest {largest} bytes: RustDDS \
                 cannot send a reply over {RUSTDDS_MAX_REPLY} bytes that its requester can read \
                 (ask for fewer parameters at a time)",
                self.name
            );
        }
        if self.overflow > 0 {
            eprintln!(
                "coplan ros: {}: {} reply(ies) dropped: {MAX_PENDING} were already waiting for \
                 requesters not matched yet",
                self.name, self.overflow
            );
        }
        self.unsent = (0, 0, Some(Instant::now()));
        self.overflow = 0;
    }

    /// Writes `r` on Cyclone with the request's header in front of its payload.
    fn reply_cyclone(&self, header: [u8; CYCLONE_HEADER], r: &R) {
        let Replies::Cyclone(w) = &self.replies else {
            return;
        };
        let sent = cdr::encode(r).map_err(|e| e.to_string()).and_then(|b| {
            let mut out = Vec::with_capacity(b.len() + CYCLONE_HEADER);
            out.extend_from_slice(&b[..4]);
            out.extend_from_slice(&header);
            out.extend_from_slice(&b[4..]);
            w.write(&out, now_ns()).map_err(|e| e.to_string())
        });
        if let Err(e) = sent {
            eprintln!("coplan ros: replying on {}: {e}", self.name);
        }
    }
}

/// A GUID's participant part.
fn prefix(g: rustdds::GUID) -> [u8; 12] {
    let b = g.to_bytes();
    core::array::from_fn(|i| b[i])
}

/// A Cyclone request's rmw_cyclonedds header and its decoded body: the encapsulation header,
/// then 16 bytes of header (a multiple of 8, so the body's alignment is unchanged), then the
/// body.
fn split_header<Q: RosType>(b: &[u8]) -> Result<([u8; CYCLONE_HEADER], Q), String> {
    if b.len() > cdr::MAX_SAMPLE {
        return Err(format!("{} bytes: more than a sample may have", b.len()));
    }
    let end = 4 + CYCLONE_HEADER;
    let header: [u8; CYCLONE_HEADER] = b
        .get(4..end)
        .and_then(|h| h.try_into().ok())
        .ok_or_else(|| format!("{} bytes: no rmw_cyclonedds request header", b.len()))?;
    let mut body = Vec::with_capacity(b.len() - CYCLONE_HEADER);
    body.extend_from_slice(&b[..4]);
    body.extend_from_slice(&b[end..]);
    let q = cdr::decode::<Q>(&body).map_err(|e| e.to_string())?;
    Ok((header, q))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::params::msg::{GetRequest, NamesRequest};

    #[test]
    fn a_cyclone_request_header_is_split_off_and_the_body_decodes() {
        let q = GetRequest(NamesRequest {
            names: vec!["frame".into(), "tau".into()],
        });
        let b = cdr::encode(&q).unwrap();
        let header: [u8; 16] = core::array::from_fn(|i| i as u8 + 1);
        let mut wire = b[..4].to_vec();
        wire.extend_from_slice(&header);
        wire.extend_from_slice(&b[4..]);
        let (h, got) = split_header::<GetRequest>(&wire).unwrap();
        assert_eq!(h, header);
        assert_eq!(got, q);
        assert!(split_header::<GetRequest>(&wire[..10]).is_err());
    }
}
