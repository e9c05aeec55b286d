//! A backend on any OpenAI-compatible Chat Completions endpoint (OpenAI, Ollama, vLLM,
//! llama.cpp server, LM Studio).
//!
//! Every call asks for structured output (`response_format` with a JSON schema, temperature 0)
//! and every reply is validated against what the dialogue needs (known action names, one prior
//! per object in [0, 1], answers only about the asked objects). An invalid reply is asked for
//! once more with the reason; a second invalid reply fails clearly. HTTP 429 and 5xx, and
//! transport errors such as time-outs, are retried with exponential back-off; the number of
//! calls per session is capped. Tokens are counted from the API's `usage` field.

use std::time::Duration;

use coplan_core::{Answer, Scene};
use serde_json::{json, Value};

use crate::backend::{Choice, Grounding, LanguageModel, Tool, Usage};
use crate::kb::KnowledgeBase;
use crate::prototype::{Prototype, Step, TargetDescription, ACTIONS};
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
        }
    }
}

/// The OpenAI-compatible backend.
pub struct OpenAi {
    cfg: OpenAiConfig,
    agent: ureq::Agent,
    usage: Usage,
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
        }
    }

    /// One HTTP call with retries; returns the reply's message content.
    fn call(
        &mut self,
        messages: &[Value],
        name: &str,
        schema: &Value,
    ) -> Result<String, DialogueError> {
        let url = format!(
            "{}/chat/completions",
            self.cfg.base_url.trim_end_matches('/')
        );
        let body = json!({
            "model": self.cfg.model,
            "temperature": 0,
            "messages": messages,
            "response_format": {"type": "json_schema",
                                "json_schema": {"name": name, "strict": true, "schema": schema}},
        });
        let mut delay = self.cfg.backoff;
        let mut last_err = String::new();
        for attempt in 0..=self.cfg.max_retries {
            if self.usage.calls >= self.cfg.max_calls {
                return Err(DialogueError::Backend(format!(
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
                Ok(resp) => {
                    let v: Value = resp.into_json().map_err(|e| {
                        DialogueError::Backend(format!("{url}: the response is not JSON: {e}"))
                    })?;
                    if let Some(u) = v.get("usage") {
                        self.usage.prompt_tokens += u["prompt_tokens"].as_u64().unwrap_or(0);
                        self.usage.completion_tokens +=
                            u["completion_tokens"].as_u64().unwrap_or(0);
                    }
                    return v["choices"][0]["message"]["content"]
                        .as_str()
                        .map(str::to_string)
                        .ok_or_else(|| {
                            DialogueError::Backend(format!(
                                "{url}: the response has no choices[0].message.content"
                            ))
                        });
                }
                Err(ureq::Error::Status(code, resp)) => {
                    let text = resp.into_string().unwrap_or_default();
                    last_err = format!(
                        "HTTP {code}: {}",
                        text.chars().take(200).collect::<String>()
                    );
                    code == 429 || code >= 500
                }
                Err(ureq::Error::Transport(t)) => {
                    last_err = format!("{t}");
                    true
                }
            };
            if !retryable {
                return Err(DialogueError::Backend(format!("{url}: {last_err}")));
            }
            if attempt < self.cfg.max_retries {
                std::thread::sleep(delay);
                delay *= 2;
            }
        }
        Err(DialogueError::Backend(format!(
            "{url}: gave up after {} attempts: {last_err}",
            self.cfg.max_retries + 1
        )))
    }

    /// Asks with a schema and validates; one more try with the reason on an invalid reply.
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
        for _ in 0..2 {
            let content = self.call(&messages, name, &schema)?;
            let parsed: Result<Value, String> =
                serde_json::from_str(&content).map_err(|e| format!("not valid JSON ({e})"));
            match parsed.and_then(|v| validate(&v)) {
                Ok(t) => return Ok(t),
                Err(why) => {
                    reason = why;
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
            "type": "object", "additionalProperties": false, "required": ["steps"],
            "properties": {"steps": {"type": "array", "items": {
                "type": "object", "additionalProperties": false,
                "required": ["action", "target", "item", "items"],
                "properties": {
                    "action": {"type": "string", "enum": ACTIONS},
                    "target": str_or_null(), "item": str_or_null(),
                    "items": {"type": "array", "items": {"type": "string"}}}}}}
        });
        let user = format!(
            "Instruction: {instruction:?}\nMap objects: {}\nKnown facts: {:?}\n\
             Draft the plan as steps from this action list: navigate (set `target` to the \
             target's description in words, e.g. \"the box\", and `item` to what is picked up \
             there, if anything), pick_up (`item`), drop_off (`items`), return_to_start, hover, \
             land. Keep the instruction's words for targets; do not resolve ambiguity. If the \
             instruction is not a task for the drone, return no steps.",
            objects_json(scene),
            kb.facts()
        );
        let steps = self.structured(user, "plan_prototype", schema, |v| {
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
                            text: text("target")
                                .ok_or(format!("steps[{i}]: navigate needs a target"))?,
                            item: text("item"),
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
                    "hover" => Step::Hover,
                    "land" => Step::Land,
                    other => return Err(format!("steps[{i}]: unknown action `{other}`")),
                };
                steps.push(step);
            }
            Ok(steps)
        })?;
        if steps.is_empty() {
            return Err(DialogueError::NotUnderstood {
                understood: String::new(),
                unparsed: instruction.to_string(),
            });
        }
        Ok(Prototype { steps })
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
                "priors": {"type": "array", "items": {"type": "object", "additionalProperties": false,
                    "required": ["id", "p"], "properties": {"id": {"type": "string", "enum": ids},
                    "p": {"type": "number"}}}},
                "tool": {"type": "string", "enum": ["none", "nearest", "farthest", "largest", "smallest", "leftmost", "rightmost", "random"]},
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
                "random" => Tool::Random,
                other => return Err(format!("unknown tool `{other}`")),
            };
            Ok(Grounding { priors, tool })
        })
    }

    fn interpret_choice(
        &mut self,
        question: &str,
        answer: &str,
        candidates: &[usize],
        scene: &Scene,
    ) -> Result<Choice, DialogueError> {
        let ids: Vec<String> = candidates
            .iter()
            .map(|&i| scene.objects[i].id.clone())
            .collect();
        let mut options = ids.clone();
        options.extend(["any", "unknown", "unreadable"].map(String::from));
        let schema = json!({"type": "object", "additionalProperties": false, "required": ["choice"],
            "properties": {"choice": {"type": "string", "enum": options}}});
        let user = format!(
            "The drone asked: {question:?}\nThe human answered: {answer:?}\nCandidates: {}\n\
             Which candidate id does the answer pick? `any` if any will do, `unknown` if the \
             human does not know, `unreadable` if the answer does not say.",
            Value::Array(
                candidates
                    .iter()
                    .map(|&i| {
                        let o = &scene.objects[i];
                        json!({"id": o.id, "label": o.label, "color": o.color})
                    })
                    .collect()
            )
        );
        self.structured(user, "choice", schema, |v| {
            let c = v["choice"].as_str().ok_or("`choice` is not a string")?;
            Ok(match c {
                "any" => Choice::Any,
                "unknown" => Choice::Unknown,
                "unreadable" => Choice::Unreadable,
                id => Choice::Object(
                    candidates[ids
                        .iter()
                        .position(|x| x == id)
                        .ok_or(format!("`{id}` is not a candidate"))?],
                ),
            })
        })
    }

    fn interpret_passability(
        &mut self,
        question: &str,
        answer: &str,
        objects: &[usize],
        scene: &Scene,
    ) -> Result<Vec<Option<Answer>>, DialogueError> {
        let ids: Vec<String> = objects
            .iter()
            .map(|&i| scene.objects[i].id.clone())
            .collect();
        let schema = json!({"type": "object", "additionalProperties": false, "required": ["answers"],
            "properties": {"answers": {"type": "array", "items": {"type": "object",
                "additionalProperties": false, "required": ["id", "answer"],
                "properties": {"id": {"type": "string", "enum": ids},
                    "answer": {"type": "string", "enum": ["passable", "blocked", "unknown", "unreadable"]}}}}}});
        let user = format!(
            "The drone asked: {question:?}\nThe human answered: {answer:?}\nObjects asked about: {}\n\
             For each object id, is it passable, blocked, unknown (the human does not know), or \
             unreadable (the answer says nothing about it)?",
            Value::Array(objects.iter().map(|&i| {
                let o = &scene.objects[i];
                json!({"id": o.id, "label": o.label, "color": o.color})
            }).collect())
        );
        self.structured(user, "passability", schema, |v| {
            let arr = v["answers"].as_array().ok_or("`answers` is not an array")?;
            let mut out: Vec<Option<Option<Answer>>> = vec![None; ids.len()];
            for e in arr {
                let id = e["id"].as_str().ok_or("an answer without an id")?;
                let k = ids
                    .iter()
                    .position(|x| x == id)
                    .ok_or(format!("`{id}` was not asked about"))?;
                if out[k].is_some() {
                    return Err(format!("`{id}` answered twice"));
                }
                out[k] = Some(match e["answer"].as_str().unwrap_or("") {
                    "passable" => Some(Answer::Passable),
                    "blocked" => Some(Answer::Blocked),
                    "unknown" => Some(Answer::Unknown),
                    "unreadable" => None,
                    other => return Err(format!("unknown answer `{other}` for `{id}`")),
                });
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
