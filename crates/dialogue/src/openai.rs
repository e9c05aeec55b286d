//! A backend on any OpenAI-compatible Chat Completions endpoint (OpenAI, Ollama, vLLM,
//! llama.cpp server, LM Studio).
//!
//! Every call asks for structured output (`response_format` with a JSON schema whose lists are
//! bounded by `maxItems`, temperature 0, `max_tokens`). A server that rejects the schema (HTTP
//! 400/422 naming `response_format`) is asked again in plain JSON mode with the schema in the
//! prompt, and that mode is kept for the session. A reply cut at the length limit is reported
//! as such. Every reply is validated against what the dialogue needs, in shape and in meaning
//! (known action names, a plan that moves and picks up only after flying somewhere, one prior
//! per object in [0, 1], answers only about the asked objects); an invalid reply gets one repair
//! turn with the validation error, and a second invalid reply fails clearly. HTTP 429 and 5xx,
//! and transport errors such as time-outs, are retried with exponential back-off; the number of
//! calls per session is capped. Tokens are counted from the API's `usage` field.

use std::time::Duration;

use coplan_core::escalate::{Ask, Reply as IntentReply};
use coplan_core::{Answer, Scene};

use crate::backend::{ChoiceReading, Reading};
use serde_json::{json, Value};

use crate::backend::{Choice, Grounding, LanguageModel, Tool, Usage};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, RouteConstraint, Step, TargetDescription, ACTIONS};
use crate::DialogueError;

/// Connection settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenAiConfig {
    /// Base URL up to and including `/v1`, e.g. `https://api.openai.com/v1` or
    /// `http://127.0.0.1:11434/v1` (Ollama).
    pub base_url: String,
    /// Model name.
    pub model: String,
    /// API key, sent as a bearer token when present.
    pub api_key: Option<String>,
    /// Time-out of one HTTP request (default 60 s).
    pub timeout: Duration,
    /// Retries after a 429, a 5xx or a transport error (default 3).
    pub max_retries: u32,
    /// First back-off delay, doubled on each retry (default 500 ms).
    pub backoff: Duration,
    /// Most HTTP calls per session (default 64).
    pub max_calls: u64,
    /// `max_tokens` of every request (default 1024): a model that loops stops there.
    pub max_tokens: u32,
}

impl OpenAiConfig {
    /// Settings with the defaults above.
    pub fn new(
        base_url: impl Into<String>,
        model: impl Into<String>,
        api_key: Option<String>,
    ) -> Self {
        OpenAiConfig {
            base_url: base_url.into(),
            model: model.into(),
            api_key,
            timeout: Duration::from_secs(60),
            max_retries: 3,
            backoff: Duration::from_millis(500),
            max_calls: 64,
            max_tokens: 1024,
        }
    }
}

/// Most steps a plan prototype may have (the schema's `maxItems`).
pub const MAX_STEPS: usize = 32;

/// The OpenAI-compatible backend.
pub struct OpenAi {
    cfg: OpenAiConfig,
    agent: ureq::Agent,
    usage: Usage,
    /// The server rejected `json_schema`: ask in plain JSON mode.
    json_mode: bool,
}

/// Why one HTTP call did not return content.
enum CallError {
    /// The server refused the structured-output schema.
    SchemaRejected(String),
    /// The reply stopped at `max_tokens`.
    Truncated(String),
    /// Anything else, final.
    Failed(DialogueError),
}

const SYSTEM: &str = "You are the planning assistant of a search-and-rescue drone. \
Answer only with JSON that matches the given schema. Be literal: do not invent objects.";

fn objects_json(scene: &Scene) -> Value {
    Value::Array(
        scene
            .objects
            .iter()
            .map(|o| {
                let c = o.rect().centre();
                json!({"id": o.id, "label": o.label, "color": o.color,
                       "centre": [c[0], c[1]], "size": [o.max[0] - o.min[0], o.max[1] - o.min[1]]})
            })
            .collect(),
    )
}

impl OpenAi {
    /// A backend with these settings.
    pub fn new(cfg: OpenAiConfig) -> Self {
        let agent = ureq::AgentBuilder::new().timeout(cfg.timeout).build();
        OpenAi {
            cfg,
            agent,
            usage: Usage::default(),
            json_mode: false,
        }
    }

    /// The reply's message content, its token usage counted; a reply cut at the length limit is
    /// [`CallError::Truncated`].
    fn content(&mut self, url: &str, resp: ureq::Response) -> Result<String, CallError> {
        let fail = |e: String| CallError::Failed(DialogueError::Backend(e));
        let v: Value = resp
            .into_json()
            .map_err(|e| fail(format!("{url}: the response is not JSON: {e}")))?;
        if let Some(u) = v.get("usage") {
            self.usage.prompt_tokens += u["prompt_tokens"].as_u64().unwrap_or(0);
            self.usage.completion_tokens += u["completion_tokens"].as_u64().unwrap_or(0);
        }
        let content = v["choices"][0]["message"]["content"]
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| {
                fail(format!(
                    "{url}: the response has no choices[0].message.content"
                ))
            })?;
        if v["choices"][0]["finish_reason"] == "length" {
            return Err(CallError::Truncated(content));
        }
        Ok(content)
    }

    /// One HTTP call with retries; returns the reply's message content.
    fn call(
        &mut self,
        messages: &[Value],
        name: &str,
        schema: &Value,
    ) -> Result<String, CallError> {
        let url = format!(
            "{}/chat/completions",
            self.cfg.base_url.trim_end_matches('/')
        );
        let response_format = if self.json_mode {
            json!({"type": "json_object"})
        } else {
            json!({"type": "json_schema",
                   "json_schema": {"name": name, "strict": true, "schema": schema}})
        };
        let body = json!({
            "model": self.cfg.model,
            "temperature": 0,
            "max_tokens": self.cfg.max_tokens,
            "messages": messages,
            "response_format": response_format,
        });
        let fail = |e: String| CallError::Failed(DialogueError::Backend(e));
        let mut delay = self.cfg.backoff;
        let mut last_err = String::new();
        for attempt in 0..=self.cfg.max_retries {
            if self.usage.calls >= self.cfg.max_calls {
                return Err(fail(format!(
                    "the budget of {} calls per session is used up",
                    self.cfg.max_calls
                )));
            }
            self.usage.calls += 1;
            let mut req = self
                .agent
                .post(&url)
                .set("Content-Type", "application/json");
            if let Some(k) = &self.cfg.api_key {
                req = req.set("Authorization", &format!("Bearer {k}"));
            }
            let retryable = match req.send_json(body.clone()) {
                Ok(resp) => return self.content(&url, resp),
                Err(ureq::Error::Status(code, resp)) => {
                    let text = resp.into_string().unwrap_or_default();
                    last_err = format!(
                        "HTTP {code}: {}",
                        text.chars().take(200).collect::<String>()
                    );
                    let lower = text.to_lowercase();
                    if (code == 400 || code == 422)
                        && !self.json_mode
                        && (lower.contains("response_format")
                            || lower.contains("json_schema")
                            || lower.contains("schema"))
                    {
                        return Err(CallError::SchemaRejected(last_err));
                    }
                    code == 429 || code >= 500
                }
                Err(ureq::Error::Transport(t)) => {
                    last_err = format!("{t}");
                    true
                }
            };
            if !retryable {
                return Err(fail(format!("{url}: {last_err}")));
            }
            if attempt < self.cfg.max_retries {
                std::thread::sleep(delay);
                delay *= 2;
            }
        }
        Err(fail(format!(
            "{url}: gave up after {} attempts: {last_err}",
            self.cfg.max_retries + 1
        )))
    }

    /// Asks with a schema and validates; one repair turn with the reason on an invalid reply.
    fn structured<T>(
        &mut self,
        user: String,
        name: &str,
        schema: Value,
        validate: impl Fn(&Value) -> Result<T, String>,
    ) -> Result<T, DialogueError> {
        let mut messages = vec![
            json!({"role": "system", "content": SYSTEM}),
            json!({"role": "user", "content": user}),
        ];
        let mut reason = String::new();
        let mut repairs = 0;
        while repairs < 2 {
            let content = match self.call(&messages, name, &schema) {
                Ok(c) => c,
                Err(CallError::SchemaRejected(why)) => {
                    // Plain JSON mode from now on: the schema goes into the prompt.
                    self.json_mode = true;
                    let last = messages.len() - 1;
                    let text = messages[last]["content"].as_str().unwrap_or("").to_string();
                    messages[last]["content"] = json!(format!(
                        "{text}\nReply with one JSON object matching this JSON schema: {schema}"
                    ));
                    reason = format!("the server refused the JSON schema ({why})");
                    continue;
                }
                Err(CallError::Truncated(content)) => {
                    reason = format!(
                        "the reply was cut at the length limit (max_tokens {})",
                        self.cfg.max_tokens
                    );
                    repairs += 1;
                    messages.push(json!({"role": "assistant", "content": content}));
                    messages.push(json!({"role": "user", "content": format!(
                        "Your reply was cut at the length limit. Reply again, shorter, with JSON matching the schema.")}));
                    continue;
                }
                Err(CallError::Failed(e)) => return Err(e),
            };
            let parsed: Result<Value, String> = if content.trim().is_empty() {
                Err("the reply is empty".into())
            } else {
                serde_json::from_str(&content).map_err(|e| format!("not valid JSON ({e})"))
            };
            match parsed.and_then(|v| validate(&v)) {
                Ok(t) => return Ok(t),
                Err(why) => {
                    reason = why;
                    repairs += 1;
                    messages.push(json!({"role": "assistant", "content": content}));
                    messages.push(json!({"role": "user", "content": format!(
                        "That reply was invalid: {reason}. Reply again with JSON matching the schema.")}));
                }
            }
        }
        Err(DialogueError::Backend(format!(
            "the reply to `{name}` was invalid twice: {reason}"
        )))
    }
}

/// The route constraints of a prototype reply (`route`: object and rule).
fn parse_route(v: &Value) -> Result<Vec<RouteConstraint>, String> {
    let mut route = Vec::new();
    for (i, r) in v["route"].as_array().into_iter().flatten().enumerate() {
        let object = r["object"]
            .as_str()
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .ok_or(format!("route[{i}]: no object"))?;
        let passable = match r["rule"].as_str() {
            Some("through") => true,
            Some("avoid") => false,
            other => return Err(format!("route[{i}]: unknown rule {other:?}")),
        };
        route.push(RouteConstraint {
            description: object.to_string(),
            passable,
            indirect: false,
        });
    }
    Ok(route)
}

/// The steps of a prototype reply, each action with the fields it needs.
fn parse_steps(v: &Value) -> Result<Vec<Step>, String> {
    let arr = v["steps"].as_array().ok_or("`steps` is not an array")?;
    let mut steps = Vec::new();
    for (i, s) in arr.iter().enumerate() {
        let text = |k: &str| {
            s[k].as_str()
                .map(str::trim)
                .filter(|t| !t.is_empty())
                .map(str::to_string)
        };
        let step = match s["action"].as_str().unwrap_or("") {
            "navigate" => Step::Navigate {
                target: TargetDescription {
                    text: text("target").ok_or(format!("steps[{i}]: navigate needs a target"))?,
                    item: text("item"),
                    ..TargetDescription::default()
                },
            },
            "pick_up" => Step::PickUp {
                item: text("item").ok_or(format!("steps[{i}]: pick_up needs an item"))?,
            },
            "drop_off" => Step::DropOff {
                items: s["items"]
                    .as_array()
                    .map(|a| {
                        a.iter()
                            .filter_map(|x| x.as_str().map(str::to_string))
                            .collect()
                    })
                    .unwrap_or_default(),
            },
            "return_to_start" => Step::ReturnToStart,
            "hover" => Step::Hover {
                seconds: s["seconds"].as_u64().and_then(|t| u32::try_from(t).ok()),
            },
            "land" => Step::Land,
            other => return Err(format!("steps[{i}]: unknown action `{other}`")),
        };
        steps.push(step);
    }
    Ok(steps)
}

fn str_or_null() -> Value {
    json!({"type": ["string", "null"]})
}

impl LanguageModel for OpenAi {
    fn name(&self) -> String {
        format!("openai:{}", self.cfg.model)
    }

    fn prototype(
        &mut self,
        instruction: &str,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Prototype, DialogueError> {
        let schema = json!({
            "type": "object", "additionalProperties": false, "required": ["steps", "route"],
            "properties": {
                "route": {"type": "array", "maxItems": MAX_STEPS, "items": {
                    "type": "object", "additionalProperties": false, "required": ["object", "rule"],
                    "properties": {"object": {"type": "string"},
                                   "rule": {"type": "string", "enum": ["avoid", "through"]}}}},
                "steps": {"type": "array", "maxItems": MAX_STEPS, "items": {
                "type": "object", "additionalProperties": false,
                "required": ["action", "target", "item", "items"],
                "properties": {
                    "action": {"type": "string", "enum": ACTIONS},
                    "target": str_or_null(), "item": str_or_null(),
                    "items": {"type": "array", "maxItems": MAX_STEPS, "items": {"type": "string"}}}}}}
        });
        let user = format!(
            "Instruction: {instruction:?}\nMap objects: {}\nKnown facts: {:?}\n\
             Draft the plan as steps from this action list: navigate (set `target` to the \
             target's description in words, e.g. \"the box\", and `item` to what is picked up \
             there, if anything), pick_up (`item`), drop_off (`items`), return_to_start, hover, \
             land. Keep the instruction's words for targets; do not resolve ambiguity. Route \
             phrases are never targets: list in `route` each object the instruction says to \
             avoid, go around or stay clear of (`avoid`), or to fly through or via \
             (`through`); \"past X\" and \"by X\" are neither. If the instruction is not a task \
             for the drone, return no steps.",
            objects_json(scene),
            kb.facts()
        );
        let (steps, route) = self.structured(user, "plan_prototype", schema, |v| {
            let route = parse_route(v)?;
            let steps = parse_steps(v)?;
            if steps.is_empty() {
                return Ok((steps, route));
            }
            // Meaning, not only shape: a plan that does not move, or picks up before flying
            // anywhere, gets the repair turn.
            Prototype {
                steps: steps.clone(),
                ..Prototype::default()
            }
            .validate()
            .map_err(|why| format!("the plan is not executable: {why}"))?;
            Ok((steps, route))
        })?;
        if steps.is_empty() {
            return Err(DialogueError::NotUnderstood {
                understood: String::new(),
                unparsed: instruction.to_string(),
            });
        }
        Ok(Prototype {
            steps,
            route,
            guesses: Vec::new(),
        })
    }

    fn ground(
        &mut self,
        target: &TargetDescription,
        scene: &Scene,
        kb: &KnowledgeBase,
    ) -> Result<Grounding, DialogueError> {
        let ids: Vec<String> = scene.objects.iter().map(|o| o.id.clone()).collect();
        let schema = json!({
            "type": "object", "additionalProperties": false, "required": ["priors", "tool", "reference"],
            "properties": {
                "priors": {"type": "array", "maxItems": ids.len(), "items": {"type": "object", "additionalProperties": false,
                    "required": ["id", "p"], "properties": {"id": {"type": "string", "enum": ids},
                    "p": {"type": "number"}}}},
                "tool": {"type": "string", "enum": ["none", "nearest", "farthest", "largest", "smallest", "leftmost", "rightmost", "topmost", "bottommost", "random"]},
                "reference": str_or_null()}
        });
        let user = format!(
            "Target description: {:?}{}\nMap objects: {}\nKnown facts: {:?}\n\
             For every object give p, the probability in [0, 1] that it is the intended target \
             (independently per object). Set `tool` when the words call for a comparison \
             (\"nearest\", \"biggest\", \"on the left\"), `random` only if the human said any \
             will do, else none; `reference` is the id of the object a distance is measured from \
             (\"the box nearest the door\"), null for the drone.",
            target.text,
            target
                .item
                .as_ref()
                .map(|i| format!(" (where the {i} is picked up)"))
                .unwrap_or_default(),
            objects_json(scene),
            kb.facts()
        );
        let n = scene.objects.len();
        self.structured(user, "grounding", schema, |v| {
            let arr = v["priors"].as_array().ok_or("`priors` is not an array")?;
            let mut priors = vec![f64::NAN; n];
            for e in arr {
                let id = e["id"].as_str().ok_or("a prior without an id")?;
                let k = ids
                    .iter()
                    .position(|x| x == id)
                    .ok_or(format!("unknown object id `{id}`"))?;
                let p = e["p"]
                    .as_f64()
                    .ok_or(format!("prior of `{id}` is not a number"))?;
                if !(0.0..=1.0).contains(&p) {
                    return Err(format!("prior of `{id}` is {p}, outside [0, 1]"));
                }
                if !priors[k].is_nan() {
                    return Err(format!("`{id}` has two priors"));
                }
                priors[k] = p;
            }
            if let Some(k) = priors.iter().position(|p| p.is_nan()) {
                return Err(format!("no prior for `{}`", ids[k]));
            }
            let from = match v["reference"].as_str() {
                Some(r) => Some(
                    ids.iter()
                        .position(|x| x == r)
                        .ok_or(format!("unknown reference `{r}`"))?,
                ),
                None => None,
            };
            let tool = match v["tool"].as_str().unwrap_or("") {
                "none" => Tool::None,
                "nearest" => Tool::Nearest { from },
                "farthest" => Tool::Farthest { from },
                "largest" => Tool::Largest,
                "smallest" => Tool::Smallest,
                "leftmost" => Tool::Leftmost,
                "rightmost" => Tool::Rightmost,
                "topmost" => Tool::Topmost,
                "bottommost" => Tool::Bottommost,
                "random" => Tool::Random,
                other => return Err(format!("unknown tool `{other}`")),
            };
            Ok(Grounding { priors, tool })
        })
    }

    fn interpret_intent(
        &mut self,
        ask: Ask,
        question: &str,
        answer: &str,
        ids: &[String],
    ) -> Result<IntentReply, DialogueError> {
        let mut options: Vec<String> = ids.to_vec();
        options.push("none".into());
        let schema = json!({"type": "object", "additionalProperties": false,
            "required": ["reading", "task", "hedged"],
            "properties": {
                "reading": {"type": "string", "enum": ["taking", "not_taking", "dont_know"]},
                "task": {"type": "string", "enum": options},
                "hedged": {"type": "boolean"}}});
        let user = format!(
            "The robot asked the human working beside it: {question:?}\nThe human answered: \
             {answer:?}\nTask ids: {ids:?}.\n\
             `reading` is `taking` when the answer clearly names the one task the human is \
             taking (or says yes to the task a yes/no question names), `not_taking` when it \
             says no to the task a yes/no question names, else `dont_know` (no task, two tasks, \
             a hedge, a task that is not listed). `task` is the task id the reading is about, \
             `none` for `dont_know`. Only the human's last correction counts. `hedged` is true \
             when the human sounds unsure (\"I think\", \"maybe\")."
        );
        let confirm = match ask {
            Ask::Confirm(a) => Some(a),
            Ask::Choose(..) => None,
        };
        self.structured(user, "intent_answer", schema, |v| {
            let reading = v["reading"].as_str().ok_or("`reading` is not a string")?;
            let task = v["task"].as_str().ok_or("`task` is not a string")?;
            let hedged = v["hedged"].as_bool().ok_or("`hedged` is not a boolean")?;
            let index = || {
                ids.iter()
                    .position(|x| x == task)
                    .ok_or(format!("`{task}` is not a task id"))
            };
            Ok(match reading {
                // An unsure answer is not used: it is evidence, and unclear evidence is none.
                _ if hedged => IntentReply::DontKnow,
                "taking" => IntentReply::Taking(index()?),
                "not_taking" => {
                    let i = index()?;
                    if confirm != Some(i) {
                        return Err(format!(
                            "`not_taking` is only an answer about the task a yes/no question names, not `{task}`"
                        ));
                    }
                    IntentReply::NotTaking(i)
                }
                "dont_know" => IntentReply::DontKnow,
                other => return Err(format!("`reading` {other:?} is not one of the three")),
            })
        })
    }

    fn interpret_choice(
        &mut self,
        question: &str,
        answer: &str,
        candidates: &[usize],
        scene: &Scene,
        robot: [f64; 2],
    ) -> Result<ChoiceReading, DialogueError> {
        let ids: Vec<String> = candidates
            .iter()
            .map(|&i| scene.objects[i].id.clone())
            .collect();
        let mut options = ids.clone();
        options.extend(["any", "unknown", "none", "unreadable"].map(String::from));
        let schema = json!({"type": "object", "additionalProperties": false, "required": ["choice", "hedged"],
            "properties": {"choice": {"type": "string", "enum": options}, "hedged": {"type": "boolean"}}});
        let user = format!(
            "The drone asked: {question:?}\nThe human answered: {answer:?}\nCandidates, in the \
             order offered: {}\nThe drone is at {robot:?}.\n\
             Which candidate id does the answer pick? `any` if any will do, `unknown` if the \
             human does not know, `none` if the human says none of them, `unreadable` if the \
             answer does not say or names more than one. Only the human's last correction \
             counts. `hedged` is true when the human sounds unsure (\"I think\", \"probably\").",
            Value::Array(
                candidates
                    .iter()
                    .map(|&i| {
                        let o = &scene.objects[i];
                        let c = o.rect().centre();
                        json!({"id": o.id, "label": o.label, "color": o.color, "centre": c})
                    })
                    .collect()
            )
        );
        self.structured(user, "choice", schema, |v| {
            let c = v["choice"].as_str().ok_or("`choice` is not a string")?;
            let hedged = v["hedged"].as_bool().ok_or("`hedged` is not a boolean")?;
            let choice = match c {
                "any" => Choice::Any,
                "unknown" => Choice::Unknown,
                "none" => Choice::NoneOfThem,
                "unreadable" => Choice::Unreadable,
                id => Choice::Object(
                    candidates[ids
                        .iter()
                        .position(|x| x == id)
                        .ok_or(format!("`{id}` is not a candidate"))?],
                ),
            };
            Ok(ChoiceReading { choice, hedged })
        })
    }

    fn interpret_passability(
        &mut self,
        question: &str,
        answer: &str,
        objects: &[usize],
        scene: &Scene,
    ) -> Result<Vec<Reading>, DialogueError> {
        let ids: Vec<String> = objects
            .iter()
            .map(|&i| scene.objects[i].id.clone())
            .collect();
        let schema = json!({"type": "object", "additionalProperties": false, "required": ["answers"],
            "properties": {"answers": {"type": "array", "maxItems": ids.len(), "items": {"type": "object",
                "additionalProperties": false, "required": ["id", "answer", "hedged"],
                "properties": {"id": {"type": "string", "enum": ids},
                    "answer": {"type": "string", "enum": ["passable", "blocked", "unknown", "unreadable"]},
                    "hedged": {"type": "boolean"}}}}}});
        let user = format!(
            "The drone asked: {question:?}\nThe human answered: {answer:?}\nObjects asked about: {}\n\
             For each object id: passable only if the human clearly says the drone may fly \
             through that object; blocked if they say no, or to go around or avoid it; unknown \
             if they do not know; unreadable if the answer says nothing clear about it. Only \
             the human's last correction counts. `hedged` is true when the human sounds unsure \
             about that object or the reading is an inference.",
            Value::Array(objects.iter().map(|&i| {
                let o = &scene.objects[i];
                json!({"id": o.id, "label": o.label, "color": o.color})
            }).collect())
        );
        self.structured(user, "passability", schema, |v| {
            let arr = v["answers"].as_array().ok_or("`answers` is not an array")?;
            let mut out: Vec<Option<Reading>> = vec![None; ids.len()];
            for e in arr {
                let id = e["id"].as_str().ok_or("an answer without an id")?;
                let k = ids
                    .iter()
                    .position(|x| x == id)
                    .ok_or(format!("`{id}` was not asked about"))?;
                if out[k].is_some() {
                    return Err(format!("`{id}` answered twice"));
                }
                let hedged = e["hedged"]
                    .as_bool()
                    .ok_or(format!("`hedged` of `{id}` is not a boolean"))?;
                let answer = match e["answer"].as_str().unwrap_or("") {
                    "passable" => Some(Answer::Passable),
                    "blocked" => Some(Answer::Blocked),
                    "unknown" => Some(Answer::Unknown),
                    "unreadable" => None,
                    other => return Err(format!("unknown answer `{other}` for `{id}`")),
                };
                out[k] = Some(Reading { answer, hedged });
            }
            if let Some(k) = out.iter().position(|a| a.is_none()) {
                return Err(format!("no answer for `{}`", ids[k]));
            }
            Ok(out.into_iter().map(|a| a.expect("checked above")).collect())
        })
    }

    fn usage(&self) -> Usage {
        self.usage
    }
}
