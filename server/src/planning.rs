//! Planning on the server: the built-in planner (reading unknown verbs with the live sentence
//! encoder when loaded), or an OpenAI-compatible LLM with a bounded, cached call that falls back to
//! the built-in planner on any failure.
//!
//! The prompt builder and the strict response parser live in the core (`plan::llm`); this module
//! only does the HTTP. The API key never leaves the server.

use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use interdreamer_core::plan::{
    self, ChatMessage, MAX_RESPONSE_BYTES, Plan, PlanError, PlannerInfo, build_llm_prompt,
    parse_llm_response,
};
use serde::{Deserialize, Serialize};

use crate::meaning::EncoderMeanings;

/// Where and how to reach the LLM.
#[derive(Debug, Clone, clap::Args)]
pub struct LlmConfig {
    /// Base URL of an OpenAI-compatible API (`https://api.openai.com/v1`, `http://localhost:11434/v1`),
    /// or the full `/chat/completions` URL. Unset: only the built-in planner is used.
    #[arg(long = "llm-url", env = "INTERDREAMER_LLM_URL")]
    pub url: Option<String>,
    /// The model to ask.
    #[arg(
        long = "llm-model",
        env = "INTERDREAMER_LLM_MODEL",
        default_value = "gpt-4o-mini"
    )]
    pub model: String,
    /// The API key, sent as a bearer token. Stays on the server.
    #[arg(
        long = "llm-api-key",
        env = "INTERDREAMER_LLM_API_KEY",
        hide_env_values = true
    )]
    pub api_key: Option<String>,
    /// Time limit for one LLM request, seconds.
    #[arg(
        long = "llm-timeout-s",
        env = "INTERDREAMER_LLM_TIMEOUT_S",
        default_value_t = 20.0
    )]
    pub timeout_s: f64,
    /// Extra attempts after a failed one (network errors and 5xx only).
    #[arg(
        long = "llm-retries",
        env = "INTERDREAMER_LLM_RETRIES",
        default_value_t = 1
    )]
    pub retries: u32,
}

impl Default for LlmConfig {
    fn default() -> Self {
        Self {
            url: None,
            model: "gpt-4o-mini".into(),
            api_key: None,
            timeout_s: 20.0,
            retries: 1,
        }
    }
}

/// Which planner a request asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum PlannerChoice {
    /// The LLM when one is configured, else the built-in planner reading unknown verbs with the
    /// live sentence encoder when one is loaded.
    #[default]
    Auto,
    /// The built-in planner with the distilled verb table, as the page plans.
    Builtin,
    Llm,
}

/// The chat-completions URL for a configured base.
pub fn completions_url(base: &str) -> String {
    let base = base.trim_end_matches('/');
    if base.ends_with("/chat/completions") {
        base.to_string()
    } else if base.ends_with("/v1") {
        format!("{base}/chat/completions")
    } else {
        format!("{base}/v1/chat/completions")
    }
}

const CACHE_CAPACITY: usize = 1024;

/// A bounded cache of LLM answers by (model, prompt text); the oldest entry goes first.
#[derive(Default)]
struct PlanCache {
    plans: HashMap<(String, String), Plan>,
    order: VecDeque<(String, String)>,
}

impl PlanCache {
    fn get(&self, key: &(String, String)) -> Option<Plan> {
        self.plans.get(key).cloned()
    }

    fn insert(&mut self, key: (String, String), plan: Plan) {
        if self.plans.insert(key.clone(), plan).is_none() {
            self.order.push_back(key);
        }
        while self.order.len() > CACHE_CAPACITY {
            if let Some(old) = self.order.pop_front() {
                self.plans.remove(&old);
            }
        }
    }
}

/// The planning service shared by the HTTP handlers and the CLI.
pub struct Planner {
    llm: Option<LlmClient>,
    cache: Mutex<PlanCache>,
    /// The live sentence encoder for verbs the lexicon lacks (`planner: auto` without an LLM,
    /// and the LLM's fallback); without it the distilled table reads them.
    meanings: Option<Arc<EncoderMeanings>>,
}

struct LlmClient {
    http: reqwest::Client,
    url: String,
    model: String,
    api_key: Option<String>,
    timeout: Duration,
    retries: u32,
}

#[derive(Serialize)]
struct ChatRequest<'a> {
    model: &'a str,
    messages: &'a [ChatMessage],
    temperature: f32,
    response_format: ResponseFormat,
}

#[derive(Serialize)]
struct ResponseFormat {
    #[serde(rename = "type")]
    kind: &'static str,
}

#[derive(Deserialize)]
struct ChatResponse {
    choices: Vec<Choice>,
}

#[derive(Deserialize)]
struct Choice {
    message: AssistantMessage,
}

#[derive(Deserialize)]
struct AssistantMessage {
    content: Option<String>,
    refusal: Option<String>,
}

/// Why an LLM attempt failed; the text goes into the plan's `fallback_reason`.
#[derive(Debug, thiserror::Error)]
enum LlmFailure {
    #[error("timeout after {0:.1} s")]
    Timeout(f64),
    #[error("HTTP {0} from the LLM")]
    Status(u16),
    #[error("cannot reach the LLM: {0}")]
    Network(String),
    #[error("the LLM answer is larger than {0} bytes")]
    TooLarge(usize),
    #[error("the LLM refused: {0}")]
    Refusal(String),
    #[error("the LLM answer is not a chat completion: {0}")]
    Malformed(String),
    #[error("{0}")]
    InvalidPlan(PlanError),
}

impl LlmFailure {
    fn from_http(error: reqwest::Error, timeout: Duration) -> Self {
        if error.is_timeout() {
            LlmFailure::Timeout(timeout.as_secs_f64())
        } else {
            LlmFailure::Network(error.without_url().to_string())
        }
    }

    fn retryable(&self) -> bool {
        matches!(self, LlmFailure::Network(_)) || matches!(self, LlmFailure::Status(s) if *s >= 500)
    }
}

/// The largest HTTP body accepted from the LLM (the content inside is limited further).
const MAX_HTTP_BODY_BYTES: usize = 4 * MAX_RESPONSE_BYTES;

impl LlmClient {
    async fn ask_once(&self, messages: &[ChatMessage]) -> Result<Plan, LlmFailure> {
        let request = ChatRequest {
            model: &self.model,
            messages,
            temperature: 0.0,
            response_format: ResponseFormat {
                kind: "json_object",
            },
        };
        let mut builder = self.http.post(&self.url).json(&request);
        if let Some(key) = &self.api_key {
            builder = builder.bearer_auth(key);
        }
        let mut response = builder
            .send()
            .await
            .map_err(|e| LlmFailure::from_http(e, self.timeout))?;
        let status = response.status();
        if !status.is_success() {
            return Err(LlmFailure::Status(status.as_u16()));
        }
        let mut body = Vec::new();
        while let Some(chunk) = response
            .chunk()
            .await
            .map_err(|e| LlmFailure::from_http(e, self.timeout))?
        {
            if body.len() + chunk.len() > MAX_HTTP_BODY_BYTES {
                return Err(LlmFailure::TooLarge(MAX_HTTP_BODY_BYTES));
            }
            body.extend_from_slice(&chunk);
        }
        let chat: ChatResponse =
            serde_json::from_slice(&body).map_err(|e| LlmFailure::Malformed(e.to_string()))?;
        let message = chat
            .choices
            .into_iter()
            .next()
            .ok_or_else(|| LlmFailure::Malformed("no choices".into()))?
            .message;
        if let Some(refusal) = message.refusal.filter(|r| !r.trim().is_empty()) {
            return Err(LlmFailure::Refusal(refusal.chars().take(200).collect()));
        }
        let content = message
            .content
            .ok_or_else(|| LlmFailure::Malformed("the message has no content".into()))?;
        let mut plan = parse_llm_response(&content).map_err(LlmFailure::InvalidPlan)?;
        plan.planner = PlannerInfo::Llm {
            model: self.model.clone(),
        };
        plan.validate().map_err(LlmFailure::InvalidPlan)?;
        Ok(plan)
    }

    /// Asks with a per-attempt time limit and a bounded number of retries.
    async fn ask(&self, text: &str) -> Result<Plan, LlmFailure> {
        let messages = build_llm_prompt(text);
        let mut attempt = 0;
        loop {
            let result = match tokio::time::timeout(self.timeout, self.ask_once(&messages)).await {
                Ok(result) => result,
                Err(_) => Err(LlmFailure::Timeout(self.timeout.as_secs_f64())),
            };
            match result {
                Err(failure) if failure.retryable() && attempt < self.retries => {
                    attempt += 1;
                    tracing::warn!(%failure, attempt, "LLM attempt failed; retrying");
                    tokio::time::sleep(Duration::from_millis(200 * u64::from(attempt))).await;
                }
                other => return other,
            }
        }
    }
}

impl Planner {
    /// A planner with the LLM path when `config.url` is set.
    pub fn new(config: &LlmConfig) -> anyhow::Result<Self> {
        let llm = match &config.url {
            None => None,
            Some(url) => {
                if !(config.timeout_s.is_finite() && config.timeout_s > 0.0) {
                    anyhow::bail!("--llm-timeout-s must be a positive number of seconds");
                }
                let timeout = Duration::from_secs_f64(config.timeout_s.min(600.0));
                let http = reqwest::Client::builder()
                    .connect_timeout(timeout)
                    .timeout(timeout)
                    .build()?;
                Some(LlmClient {
                    http,
                    url: completions_url(url),
                    model: config.model.clone(),
                    api_key: config.api_key.clone().filter(|k| !k.is_empty()),
                    timeout,
                    retries: config.retries.min(5),
                })
            }
        };
        Ok(Self {
            llm,
            cache: Mutex::new(PlanCache::default()),
            meanings: None,
        })
    }

    /// A planner with only the built-in path.
    pub fn builtin_only() -> Self {
        Self {
            llm: None,
            cache: Mutex::new(PlanCache::default()),
            meanings: None,
        }
    }

    /// This planner, reading unknown verbs with the live encoder where it plans on its own.
    pub fn with_encoder(mut self, meanings: Arc<EncoderMeanings>) -> Self {
        self.meanings = Some(meanings);
        self
    }

    /// Whether the live encoder is loaded.
    pub fn encoder_loaded(&self) -> bool {
        self.meanings.is_some()
    }

    /// The built-in planner where the server plans on its own: with the live encoder when loaded.
    fn plan_own(&self, text: &str) -> Result<Plan, PlanError> {
        match &self.meanings {
            Some(m) => plan::plan_builtin_with(text, m.as_ref()),
            None => plan::plan_builtin(text),
        }
    }

    /// Whether an LLM is configured (the browser may ask; it never learns which or where).
    pub fn llm_configured(&self) -> bool {
        self.llm.is_some()
    }

    /// Plans `text`. Bad text is an error; LLM failures fall back to the built-in planner, and
    /// the plan's `planner.fallback_reason` says why.
    pub async fn plan(&self, text: &str, choice: PlannerChoice) -> Result<Plan, PlanError> {
        plan::check_text(text)?;
        let llm = match (choice, &self.llm) {
            (PlannerChoice::Builtin, _) => return plan::plan_builtin(text),
            (PlannerChoice::Auto, None) => return self.plan_own(text),
            (PlannerChoice::Llm, None) => {
                return Ok(self
                    .plan_own(text)?
                    .with_fallback_reason("no LLM is configured on this server"));
            }
            (_, Some(llm)) => llm,
        };
        let key = (llm.model.clone(), text.to_string());
        if let Some(plan) = self.cache.lock().ok().and_then(|c| c.get(&key)) {
            return Ok(plan);
        }
        match llm.ask(text).await {
            Ok(plan) => {
                if let Ok(mut cache) = self.cache.lock() {
                    cache.insert(key, plan.clone());
                }
                Ok(plan)
            }
            Err(failure) => {
                tracing::warn!(%failure, "LLM planning failed; using the built-in planner");
                Ok(self
                    .plan_own(text)?
                    .with_fallback_reason(failure.to_string()))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completions_url_accepts_bases_and_full_urls() {
        assert_eq!(
            completions_url("http://localhost:11434/v1"),
            "http://localhost:11434/v1/chat/completions"
        );
        assert_eq!(
            completions_url("http://h:1/v1/chat/completions/"),
            "http://h:1/v1/chat/completions"
        );
        assert_eq!(
            completions_url("http://h:1"),
            "http://h:1/v1/chat/completions"
        );
    }

    #[test]
    fn cache_is_bounded_and_evicts_the_oldest() {
        let plan = plan::plan_builtin("a person picks up the small box with both hands").unwrap();
        let mut cache = PlanCache::default();
        for i in 0..(CACHE_CAPACITY + 10) {
            cache.insert(("m".into(), format!("text {i}")), plan.clone());
        }
        assert_eq!(cache.plans.len(), CACHE_CAPACITY);
        assert!(cache.get(&("m".into(), "text 0".into())).is_none());
        assert!(
            cache
                .get(&("m".into(), format!("text {}", CACHE_CAPACITY + 9)))
                .is_some()
        );
    }
}
