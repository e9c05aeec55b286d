//! The OpenAI-compatible client against a fake server on 127.0.0.1 (real HTTP over loopback):
//! structured replies, token accounting, malformed JSON, a time-out, 429 then success.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use coplan_core::{Answer, Scene};
use coplan_dialogue::{
    run_session, Config, DialogueError, KnowledgeBase, LanguageModel, NoRecord, OpenAi,
    OpenAiConfig, Reading, ScriptedHuman, Step, TargetDescription, Tool, Truth,
};
use serde_json::{json, Value};

/// One scripted reply: status, body, and a delay before answering.
#[derive(Clone)]
struct Reply {
    status: u16,
    body: String,
    delay: Duration,
}

fn ok(content: &Value, prompt: u64, completion: u64) -> Reply {
    Reply {
        status: 200,
        body: json!({
            "id": "x", "object": "chat.completion",
            "choices": [{"index": 0, "message": {"role": "assistant", "content": content.to_string()}}],
            "usage": {"prompt_tokens": prompt, "completion_tokens": completion, "total_tokens": prompt + completion}
        })
        .to_string(),
        delay: Duration::ZERO,
    }
}

fn raw(content: &str) -> Reply {
    Reply {
        status: 200,
        body: json!({"choices": [{"message": {"content": content}}],
                     "usage": {"prompt_tokens": 5, "completion_tokens": 1}})
        .to_string(),
        delay: Duration::ZERO,
    }
}

/// A fake server answering the scripted replies in order; returns its base URL and the request
/// bodies it received.
fn serve(replies: Vec<Reply>) -> (String, Arc<Mutex<Vec<Value>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = listener.local_addr().expect("addr");
    let seen = Arc::new(Mutex::new(Vec::new()));
    let seen2 = seen.clone();
    std::thread::spawn(move || {
        for reply in replies {
            let Ok((stream, _)) = listener.accept() else {
                return;
            };
            let mut reader = BufReader::new(stream.try_clone().expect("clone"));
            let mut len = 0usize;
            let mut line = String::new();
            loop {
                line.clear();
                if reader.read_line(&mut line).unwrap_or(0) == 0 {
                    break;
                }
                let l = line.trim_end();
                if l.is_empty() {
                    break;
                }
                if let Some(v) = l.to_ascii_lowercase().strip_prefix("content-length:") {
                    len = v.trim().parse().unwrap_or(0);
                }
            }
            let mut body = vec![0u8; len];
            let _ = reader.read_exact(&mut body);
            if let Ok(v) = serde_json::from_slice::<Value>(&body) {
                seen2.lock().expect("lock").push(v);
            }
            std::thread::sleep(reply.delay);
            let reason = if reply.status == 200 { "OK" } else { "Error" };
            let mut s = stream;
            let _ = write!(
                s,
                "HTTP/1.1 {} {reason}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{}",
                reply.status,
                reply.body.len(),
                reply.body
            );
            let _ = s.flush();
        }
    });
    (format!("http://{addr}/v1"), seen)
}

fn client(base: &str) -> OpenAi {
    let mut cfg = OpenAiConfig::new(base, "test-model", Some("sk-test".into()));
    cfg.timeout = Duration::from_millis(500);
    cfg.backoff = Duration::from_millis(10);
    cfg.max_retries = 2;
    OpenAi::new(cfg)
}

fn arena() -> Scene {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/paper-arena.json"
    ))
    .expect("scene");
    Scene::from_json(&text).expect("valid")
}

fn prototype_reply() -> Value {
    json!({"steps": [
        {"action": "navigate", "target": "the box", "item": "medicine", "items": []},
        {"action": "pick_up", "target": null, "item": "medicine", "items": []},
        {"action": "navigate", "target": "the person", "item": null, "items": []},
        {"action": "drop_off", "target": null, "item": null, "items": ["medicine"]}
    ]})
}

#[test]
fn structured_prototype_and_token_accounting() {
    let (base, seen) = serve(vec![ok(&prototype_reply(), 120, 40)]);
    let mut m = client(&base);
    let p = m
        .prototype(
            "Get the medicine from the box and deliver it to the person",
            &arena(),
            &KnowledgeBase::default(),
        )
        .expect("prototype");
    assert_eq!(p.steps.len(), 4);
    assert!(matches!(&p.steps[0], Step::Navigate { target } if target.text == "the box"));
    let u = m.usage();
    assert_eq!(
        (u.calls, u.prompt_tokens, u.completion_tokens),
        (1, 120, 40)
    );
    let req = &seen.lock().expect("lock")[0];
    assert_eq!(req["model"], "test-model");
    assert_eq!(req["response_format"]["type"], "json_schema");
    assert_eq!(req["temperature"], 0);
}

#[test]
fn malformed_reply_is_asked_again_once_then_fails() {
    let (base, seen) = serve(vec![raw("{not json"), ok(&prototype_reply(), 10, 5)]);
    let mut m = client(&base);
    let p = m.prototype("get the medicine", &arena(), &KnowledgeBase::default());
    assert!(p.is_ok(), "{p:?}");
    // The second request carries the reason.
    let reqs = seen.lock().expect("lock");
    let msgs = reqs[1]["messages"].as_array().expect("messages");
    assert!(msgs.last().expect("msg")["content"]
        .as_str()
        .expect("s")
        .contains("invalid"));
    drop(reqs);

    let bad = json!({"steps": [{"action": "dance", "target": null, "item": null, "items": []}]});
    let (base, _) = serve(vec![ok(&bad, 1, 1), raw("[]")]);
    let mut m = client(&base);
    let e = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect_err("fails");
    let msg = e.to_string();
    assert!(msg.contains("invalid twice"), "{msg}");
}

#[test]
fn grounding_reply_is_validated() {
    let scene = arena();
    let ids: Vec<String> = scene.objects.iter().map(|o| o.id.clone()).collect();
    let priors: Vec<Value> = ids
        .iter()
        .map(|id| json!({"id": id, "p": if id.ends_with("box") { 0.9 } else { 0.0 }}))
        .collect();
    let missing: Vec<Value> = priors[1..].to_vec();
    let good = json!({"priors": priors, "tool": "nearest", "reference": null});
    let (base, _) = serve(vec![
        ok(
            &json!({"priors": missing, "tool": "none", "reference": null}),
            1,
            1,
        ),
        ok(&good, 1, 1),
    ]);
    let mut m = client(&base);
    let g = m
        .ground(
            &TargetDescription {
                text: "the nearest box".into(),
                item: None,
                ..Default::default()
            },
            &scene,
            &KnowledgeBase::default(),
        )
        .expect("second reply is valid");
    assert_eq!(g.tool, Tool::Nearest { from: None });
    assert_eq!(g.priors.len(), scene.objects.len());
}

#[test]
fn passability_reply_per_object() {
    let scene = arena();
    let net = scene.object_index("net").expect("net");
    let yb = scene.object_index("yellow-box").expect("yb");
    let reply = json!({"answers": [{"id": "net", "answer": "passable", "hedged": false}, {"id": "yellow-box", "answer": "unknown", "hedged": false}]});
    let (base, _) = serve(vec![ok(&reply, 1, 1)]);
    let mut m = client(&base);
    let a = m
        .interpret_passability(
            "Can I fly through the net and the yellow box?",
            "the net yes, no idea about the box",
            &[net, yb],
            &scene,
        )
        .expect("reads");
    assert_eq!(
        a,
        vec![
            Reading::clear(Answer::Passable),
            Reading::clear(Answer::Unknown)
        ]
    );
}

#[test]
fn timeout_is_a_clear_error() {
    let slow = Reply {
        status: 200,
        body: "{}".into(),
        delay: Duration::from_millis(1500),
    };
    let (base, _) = serve(vec![slow.clone(), slow.clone(), slow]);
    let mut m = client(&base);
    let e = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect_err("times out");
    let msg = e.to_string();
    assert!(msg.contains("gave up after 3 attempts"), "{msg}");
    assert!(
        msg.to_lowercase().contains("timed out") || msg.to_lowercase().contains("timeout"),
        "{msg}"
    );
}

#[test]
fn rate_limit_then_success() {
    let limited = Reply {
        status: 429,
        body: r#"{"error": {"message": "rate limited"}}"#.into(),
        delay: Duration::ZERO,
    };
    let (base, _) = serve(vec![limited, ok(&prototype_reply(), 7, 3)]);
    let mut m = client(&base);
    let p = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("retried");
    assert_eq!(p.steps.len(), 4);
    assert_eq!(m.usage().calls, 2);
    assert_eq!(m.usage().prompt_tokens, 7);
}

#[test]
fn client_error_is_not_retried() {
    let bad = Reply {
        status: 401,
        body: r#"{"error": {"message": "bad key"}}"#.into(),
        delay: Duration::ZERO,
    };
    let (base, _) = serve(vec![bad]);
    let mut m = client(&base);
    let e = m
        .prototype("x", &arena(), &KnowledgeBase::default())
        .expect_err("401");
    assert!(
        matches!(e, DialogueError::Backend(ref s) if s.contains("HTTP 401")),
        "{e}"
    );
    assert_eq!(m.usage().calls, 1);
}

#[test]
fn whole_session_over_the_api() {
    let scene = arena();
    let ids: Vec<String> = scene.objects.iter().map(|o| o.id.clone()).collect();
    let ground = |winners: &[&str]| {
        let priors: Vec<Value> = ids
            .iter()
            .map(|id| json!({"id": id, "p": if winners.contains(&id.as_str()) { 0.9 } else { 0.01 }}))
            .collect();
        json!({"priors": priors, "tool": "none", "reference": null})
    };
    // Every target is grounded once before the first question (the box, the person), then the
    // box again once the answer is known, and the person again with the new knowledge.
    let replies = vec![
        ok(&prototype_reply(), 100, 50),
        ok(&ground(&["blue-box", "black-box", "yellow-box"]), 100, 20),
        ok(&ground(&["person"]), 100, 20),
        ok(&json!({"choice": "black-box", "hedged": false}), 50, 5),
        ok(&ground(&["black-box"]), 100, 20),
        ok(&ground(&["person"]), 100, 20),
        ok(
            &json!({"answers": [{"id": "net", "answer": "blocked", "hedged": false}]}),
            50,
            5,
        ),
    ];
    let (base, _) = serve(replies);
    let mut m = client(&base);
    let truth: Truth = serde_json::from_value(json!({
        "items": {"medicine": "black-box"}, "passable": {"net": false, "yellow-box": false}
    }))
    .expect("truth");
    let mut human = ScriptedHuman::new(truth, &scene);
    let out = run_session(
        &scene,
        "Get the medicine from the box and deliver it to the person",
        &mut m,
        &mut human,
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    )
    .expect("session");
    assert_eq!(out.targets[0].object, "black-box");
    assert!(out.complete());
    assert_eq!(out.metrics.usage.calls, 7);
    assert_eq!(out.metrics.usage.prompt_tokens, 600);
    assert_eq!(out.metrics.usage.completion_tokens, 140);
}

/// A reply stopped by `max_tokens` (a model that loops) is reported as cut, repaired once.
fn cut(content: &str) -> Reply {
    Reply {
        status: 200,
        body: json!({"choices": [{"message": {"content": content}, "finish_reason": "length"}],
                     "usage": {"prompt_tokens": 5, "completion_tokens": 1024}})
        .to_string(),
        delay: Duration::ZERO,
    }
}

#[test]
fn requests_bound_the_reply_and_the_lists() {
    let (base, seen) = serve(vec![ok(&prototype_reply(), 1, 1)]);
    let mut m = client(&base);
    m.prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("prototype");
    let req = &seen.lock().expect("lock")[0];
    assert_eq!(req["max_tokens"], 1024);
    let steps = &req["response_format"]["json_schema"]["schema"]["properties"]["steps"];
    assert_eq!(steps["maxItems"], 32);
}

#[test]
fn a_looping_model_is_cut_and_said_so() {
    let looping = "{\"steps\": [".to_string() + &"{\"action\": \"hover\"},".repeat(200);
    let (base, _) = serve(vec![cut(&looping), cut(&looping)]);
    let mut m = client(&base);
    let e = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect_err("cut twice");
    assert!(e.to_string().contains("cut at the length limit"), "{e}");
    assert_eq!(m.usage().calls, 2);
}

#[test]
fn a_truncated_reply_is_repaired() {
    let (base, seen) = serve(vec![
        cut("{\"steps\": [{\"action\": \"navi"),
        ok(&prototype_reply(), 1, 1),
    ]);
    let mut m = client(&base);
    let p = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("repaired");
    assert_eq!(p.steps.len(), 4);
    let second = &seen.lock().expect("lock")[1];
    let last = second["messages"]
        .as_array()
        .expect("messages")
        .last()
        .cloned();
    assert!(last.expect("a repair turn")["content"]
        .as_str()
        .expect("text")
        .contains("cut at the length limit"));
}

#[test]
fn empty_and_out_of_range_replies_get_one_repair_turn() {
    let (base, _) = serve(vec![raw(""), raw("")]);
    let mut m = client(&base);
    let e = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect_err("empty twice");
    assert!(e.to_string().contains("empty"), "{e}");

    let scene = arena();
    let priors: Vec<Value> = scene
        .objects
        .iter()
        .map(|o| json!({"id": o.id, "p": 1.7}))
        .collect();
    let bad = json!({"priors": priors, "tool": "none", "reference": null});
    let (base, seen) = serve(vec![ok(&bad, 1, 1), ok(&bad, 1, 1)]);
    let mut m = client(&base);
    let e = m
        .ground(
            &TargetDescription {
                text: "the box".into(),
                item: None,
                ..Default::default()
            },
            &scene,
            &KnowledgeBase::default(),
        )
        .expect_err("out of range twice");
    assert!(e.to_string().contains("outside [0, 1]"), "{e}");
    let second = &seen.lock().expect("lock")[1];
    assert!(second["messages"].to_string().contains("outside [0, 1]"));
}

#[test]
fn a_plan_in_the_wrong_order_gets_a_repair_turn() {
    let wrong = json!({"steps": [
        {"action": "pick_up", "target": null, "item": "medicine", "items": []},
        {"action": "navigate", "target": "the person", "item": null, "items": []}
    ]});
    let (base, seen) = serve(vec![ok(&wrong, 1, 1), ok(&prototype_reply(), 1, 1)]);
    let mut m = client(&base);
    let p = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("repaired");
    assert_eq!(p.steps.len(), 4);
    assert!(seen.lock().expect("lock")[1]["messages"]
        .to_string()
        .contains("before flying anywhere"));
    // No navigate step at all, twice: refused, never "success".
    let still =
        json!({"steps": [{"action": "pick_up", "target": null, "item": "box", "items": []}]});
    let (base, _) = serve(vec![ok(&still, 1, 1), ok(&still, 1, 1)]);
    let mut m = client(&base);
    let e = m
        .prototype("pick up the box", &arena(), &KnowledgeBase::default())
        .expect_err("never moves");
    assert!(e.to_string().contains("never moves"), "{e}");
}

#[test]
fn a_server_without_json_schema_gets_plain_json_mode() {
    let refuse = Reply {
        status: 400,
        body: r#"{"error": {"message": "response_format json_schema is not supported"}}"#.into(),
        delay: Duration::ZERO,
    };
    let (base, seen) = serve(vec![
        refuse,
        ok(&prototype_reply(), 1, 1),
        ok(&prototype_reply(), 1, 1),
    ]);
    let mut m = client(&base);
    let p = m
        .prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("json mode");
    assert_eq!(p.steps.len(), 4);
    // The mode sticks for the session.
    m.prototype("get the medicine", &arena(), &KnowledgeBase::default())
        .expect("json mode again");
    let seen = seen.lock().expect("lock");
    assert_eq!(seen[1]["response_format"]["type"], "json_object");
    assert!(seen[1]["messages"].to_string().contains("JSON schema"));
    assert_eq!(seen[2]["response_format"]["type"], "json_object");
}

/// Mode 2 (beyond the paper): the answer to "which task are you taking?" read by the model,
/// under the offline reader's rule (a hedge or a reading about an unnamed task does not count).
#[test]
fn mode2_answers_are_read_by_the_model_under_the_strict_rule() {
    use coplan_core::escalate::{Ask, Reply as IntentReply};
    let ids: Vec<String> = ["black-box", "blue-box", "person"]
        .map(String::from)
        .to_vec();
    let q = "Which one are you taking: the blue box or the person?";
    let taking = json!({"reading": "taking", "task": "blue-box", "hedged": false});
    let hedged = json!({"reading": "taking", "task": "blue-box", "hedged": true});
    // "not taking" is only about the task a yes/no question names: one repair turn, then fixed.
    let wrong = json!({"reading": "not_taking", "task": "person", "hedged": false});
    let unknown = json!({"reading": "dont_know", "task": "none", "hedged": false});
    let (base, seen) = serve(vec![
        ok(&taking, 1, 1),
        ok(&hedged, 1, 1),
        ok(&wrong, 1, 1),
        ok(&unknown, 1, 1),
    ]);
    let mut m = client(&base);
    let ask = Ask::Choose(1, 2);
    assert_eq!(
        m.interpret_intent(ask, q, "the blue one", &ids)
            .expect("reads"),
        IntentReply::Taking(1)
    );
    assert_eq!(
        m.interpret_intent(ask, q, "I think the blue one", &ids)
            .expect("reads"),
        IntentReply::DontKnow
    );
    assert_eq!(
        m.interpret_intent(ask, q, "not the person", &ids)
            .expect("reads after a repair"),
        IntentReply::DontKnow
    );
    let seen = seen.lock().expect("lock");
    assert!(seen[0]["messages"]
        .to_string()
        .contains("blue box or the person"));
    assert!(seen[3]["messages"]
        .to_string()
        .contains("only an answer about the task a yes/no question names"));
    // The offline backend reads with the lexicon.
    let mut off = coplan_dialogue::Offline::new();
    assert_eq!(
        off.interpret_intent(Ask::Confirm(1), "Are you taking the blue box?", "yes", &ids)
            .expect("reads"),
        IntentReply::Taking(1)
    );
}

/// The ids a passability request asks about: the `enum` of `answers[].id` in its JSON schema.
fn asked_ids(body: &Value) -> Option<Vec<String>> {
    fn find(v: &Value) -> Option<Vec<String>> {
        if let Some(ids) = v.pointer("/properties/answers/items/properties/id/enum") {
            return ids.as_array().map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str().map(str::to_string))
                    .collect()
            });
        }
        match v {
            Value::Object(m) => m.values().find_map(find),
            Value::Array(a) => a.iter().find_map(find),
            _ => None,
        }
    }
    find(body)
}

/// A fake endpoint whose model answers `fixed` in order, then reads every obstacle answer as
/// `passable`, not hedged, whatever the operator said.
fn serve_credulous(fixed: Vec<Reply>) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = listener.local_addr().expect("addr");
    std::thread::spawn(move || {
        let mut fixed = fixed.into_iter();
        for stream in listener.incoming() {
            let Ok(stream) = stream else { return };
            let mut reader = BufReader::new(stream.try_clone().expect("clone"));
            let mut len = 0usize;
            let mut line = String::new();
            loop {
                line.clear();
                if reader.read_line(&mut line).unwrap_or(0) == 0 || line.trim_end().is_empty() {
                    break;
                }
                if let Some(v) = line
                    .trim_end()
                    .to_ascii_lowercase()
                    .strip_prefix("content-length:")
                {
                    len = v.trim().parse().unwrap_or(0);
                }
            }
            let mut body = vec![0u8; len];
            let _ = reader.read_exact(&mut body);
            let request: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
            let reply = match asked_ids(&request) {
                Some(ids) => ok(
                    &json!({"answers": ids.iter().map(|id| json!({"id": id, "answer": "passable", "hedged": false})).collect::<Vec<_>>()}),
                    10,
                    5,
                ),
                None => fixed.next().unwrap_or_else(|| raw("{}")),
            };
            let mut s = stream;
            let _ = write!(
                s,
                "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{}",
                reply.body.len(),
                reply.body
            );
            let _ = s.flush();
        }
    });
    format!("http://{addr}/v1")
}

/// An operator who says "No." to every obstacle question and every read-back, and names the
/// black box when asked which box.
struct SaysNo {
    asked: Vec<String>,
}

impl coplan_dialogue::ImmediateHuman for SaysNo {
    fn answer(
        &mut self,
        q: &coplan_dialogue::Question,
    ) -> Result<String, coplan_dialogue::HumanError> {
        self.asked.push(q.text.clone());
        Ok(match &q.topic {
            coplan_dialogue::Topic::Target { .. } => "The black box.".into(),
            _ => "No.".into(),
        })
    }
}

/// Issue 30, deliverable 4: the backend's "passable" stands only under the answer rule. Behind a
/// model that reads every obstacle answer as passable, the operator's "No." to "Can I fly
/// through the net?" keeps the plan out of the net.
#[test]
fn a_credulous_model_cannot_fly_through_a_no() {
    let scene = arena();
    let ids: Vec<String> = scene.objects.iter().map(|o| o.id.clone()).collect();
    let ground = |winners: &[&str]| {
        let priors: Vec<Value> = ids
            .iter()
            .map(|id| json!({"id": id, "p": if winners.contains(&id.as_str()) { 0.9 } else { 0.01 }}))
            .collect();
        json!({"priors": priors, "tool": "none", "reference": null})
    };
    let fixed = vec![
        ok(&prototype_reply(), 100, 50),
        ok(&ground(&["blue-box", "black-box", "yellow-box"]), 100, 20),
        ok(&ground(&["person"]), 100, 20),
        ok(&json!({"choice": "black-box", "hedged": false}), 50, 5),
        ok(&ground(&["black-box"]), 100, 20),
        ok(&ground(&["person"]), 100, 20),
    ];
    let base = serve_credulous(fixed);
    let mut m = client(&base);
    let mut human = SaysNo { asked: Vec::new() };
    let out = run_session(
        &scene,
        "Get the medicine from the box and deliver it to the person",
        &mut m,
        &mut human,
        &mut NoRecord,
        Config::default(),
        KnowledgeBase::default(),
    )
    .expect("session");
    assert!(
        human
            .asked
            .iter()
            .any(|q| q.starts_with("Can I fly through") && q.contains("the net")),
        "the net was asked about: {:?}",
        human.asked
    );
    assert_eq!(out.kb.passable.get("net"), Some(&false), "{:?}", out.kb);
    for leg in out.legs.iter().filter_map(|l| l.path.as_ref()) {
        assert!(
            !leg.hypothesis.iter().any(|h| h == "net"),
            "{:?}",
            leg.hypothesis
        );
    }
}
