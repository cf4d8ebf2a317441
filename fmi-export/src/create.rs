//! What makes an instance, for both ABIs: fmi2Instantiate and
//! fmi3InstantiateCoSimulation hand over their arguments already converted from C, and
//! this module decides — a non-empty instance name, a valid variable table, the token
//! of this very binary (fmuGUID or instantiationToken), a usable resource directory,
//! then the model's own `instantiate`. Every refusal is logged with the function's name
//! and yields no instance. The FFI files only convert.

use std::path::PathBuf;

use crate::instance::Instance;
use crate::logging::{LogFilter, LogSink, Logger, Status, LOG_STATUS_ERROR, LOG_STATUS_WARNING};
use crate::model::{InstantiateContext, Model};
use crate::model_description::unit_table;
use crate::variable::{check_table, Variable};

/// The resource argument as the master gave it, converted by the FFI.
#[derive(Debug, Clone, PartialEq)]
pub enum ResourceArg {
    /// None given (NULL).
    Absent,
    /// A directory.
    Dir(PathBuf),
    /// Given but unusable; the reason.
    Invalid(String),
}

/// One instantiation request, converted from C.
pub struct Request<M: Model> {
    /// The C function, for messages (`fmi2Instantiate`).
    pub function: &'static str,
    /// `instanceName`.
    pub name: String,
    /// The token the master passed (`fmuGUID`, `instantiationToken`), None for NULL.
    pub token: Option<String>,
    /// The token's argument name, for messages.
    pub token_name: &'static str,
    /// This binary's token, from the variable table.
    pub expected_token: fn(&[Variable<M>]) -> String,
    /// The resource argument.
    pub resource: ResourceArg,
    /// The resource argument's name, for messages (`resource location`).
    pub resource_name: &'static str,
    /// `loggingOn`.
    pub logging_on: bool,
}

/// The instance the request asks for, or None after logging why not through `sink`, the
/// master's callback, which becomes the instance's logger.
pub fn create<M: Model>(req: Request<M>, sink: LogSink) -> Option<Instance<M>> {
    let say: &dyn Fn(Status, &str, &str) = &*sink;
    let fail = |msg: String| {
        say(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!("{}: {msg}", req.function),
        );
        None
    };
    if req.name.is_empty() {
        return fail("instanceName must be a non-empty string".into());
    }
    let vars = M::variables();
    if let Err(e) = check_table(&vars, &unit_table::<M>()) {
        return fail(format!("the model's variable table is invalid: {e}"));
    }
    let expected = (req.expected_token)(&vars);
    match &req.token {
        Some(g) if *g == expected => {}
        g => {
            return fail(format!(
                "{} {:?} does not match this binary's {expected} (modelDescription.xml and binary from different builds?)",
                req.token_name,
                g.clone().unwrap_or_default(),
            ))
        }
    }
    let resource_dir = match req.resource {
        ResourceArg::Absent => {
            if req.logging_on {
                say(
                    Status::Warning,
                    LOG_STATUS_WARNING,
                    &format!("{}: no {} given", req.function, req.resource_name),
                );
            }
            None
        }
        ResourceArg::Dir(p) => Some(p),
        ResourceArg::Invalid(e) => return fail(e),
    };
    let ctx = InstantiateContext {
        instance_name: &req.name,
        resource_dir,
        logging_on: req.logging_on,
    };
    let filter = LogFilter::new(M::info().log_categories, req.logging_on);
    let model = match M::instantiate(&ctx, &Logger::new(say, &filter)) {
        Ok(m) => m,
        Err(e) => return fail(e.0),
    };
    let name = req.name.clone();
    Instance::new(name, expected, vars, model, req.logging_on, sink).ok()
}
