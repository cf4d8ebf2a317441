//! The `fmi3*` half of [`export_fmu!`](crate::export_fmu): every function of
//! `fmi3Functions.h`, each a one-line call into [`super::ffi`]. The functions of the
//! interfaces this layer does not provide were written out from the header's
//! signatures, so that every symbol has the C type the standard gives it.

/// Emit the FMI 3.0 functions for a [`Model`](crate::Model) type (used by
/// [`export_fmu!`](crate::export_fmu); not called directly).
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use $crate::fmi3::ffi as ffi3;
            use $crate::fmi3::types::*;
            use $crate::instance::{allowed, Fmi3Options};
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                ffi3::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                instance: fmi3Instance,
                logging_on: fmi3Boolean,
                n_categories: usize,
                categories: *const fmi3String,
            ) -> fmi3Status {
                unsafe { ffi3::set_debug_logging::<M>(instance, logging_on, n_categories, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                _instance_name: fmi3String,
                _instantiation_token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                instance_environment: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                unsafe {
                    ffi3::instantiate_unsupported::<M>(
                        "fmi3InstantiateModelExchange",
                        instance_environment,
                        log_message,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instance_name: fmi3String,
                instantiation_token: fmi3String,
                resource_path: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                _required_intermediate_variables: *const fmi3ValueReference,
                _n_required_intermediate_variables: usize,
                instance_environment: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                unsafe {
                    ffi3::instantiate_co_simulation::<M>(
                        instance_name,
                        instantiation_token,
                        resource_path,
                        logging_on,
                        Fmi3Options {
                            event_mode_used,
                            early_return_allowed,
                        },
                        instance_environment,
                        log_message,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _instance_name: fmi3String,
                _instantiation_token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                instance_environment: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock_preemption: fmi3LockPreemptionCallback,
                _unlock_preemption: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                unsafe {
                    ffi3::instantiate_unsupported::<M>(
                        "fmi3InstantiateScheduledExecution",
                        instance_environment,
                        log_message,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
                unsafe { ffi3::free_instance::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                instance: fmi3Instance,
                tolerance_defined: fmi3Boolean,
                tolerance: fmi3Float64,
                start_time: fmi3Float64,
                stop_time_defined: fmi3Boolean,
                stop_time: fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    ffi3::enter_initialization_mode::<M>(
                        instance,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { ffi3::exit_initialization_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { ffi3::enter_event_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
                unsafe { ffi3::terminate::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
                unsafe { ffi3::reset::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { ffi3::enter_step_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *mut fmi3Float64,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::get_float64::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *mut fmi3Int32,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::get_int32::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *mut fmi3Boolean,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::get_boolean::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *const fmi3Float64,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::set_float64::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *const fmi3Int32,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::set_int32::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *const fmi3Boolean,
                n_values: usize,
            ) -> fmi3Status {
                unsafe {
                    ffi3::set_boolean::<M>(instance, value_references, n_value_references, values, n_values)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                instance: fmi3Instance,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { ffi3::get_fmu_state::<M>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                instance: fmi3Instance,
                state: fmi3FMUState,
            ) -> fmi3Status {
                unsafe { ffi3::set_fmu_state::<M>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                instance: fmi3Instance,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { ffi3::free_fmu_state::<M>(instance, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                instance: fmi3Instance,
                state: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                unsafe { ffi3::serialized_fmu_state_size::<M>(instance, state, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                instance: fmi3Instance,
                state: fmi3FMUState,
                serialized_state: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                unsafe { ffi3::serialize_fmu_state::<M>(instance, state, serialized_state, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                instance: fmi3Instance,
                serialized_state: *const fmi3Byte,
                size: usize,
                state: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { ffi3::deserialize_fmu_state::<M>(instance, serialized_state, size, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                instance: fmi3Instance,
                discrete_states_need_update: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                nominals_of_continuous_states_changed: *mut fmi3Boolean,
                values_of_continuous_states_changed: *mut fmi3Boolean,
                next_event_time_defined: *mut fmi3Boolean,
                next_event_time: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    ffi3::update_discrete_states::<M>(
                        instance,
                        discrete_states_need_update,
                        terminate_simulation,
                        nominals_of_continuous_states_changed,
                        values_of_continuous_states_changed,
                        next_event_time_defined,
                        next_event_time,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                instance: fmi3Instance,
                current_communication_point: fmi3Float64,
                communication_step_size: fmi3Float64,
                no_set_fmu_state_prior_to_current_point: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    ffi3::do_step::<M>(
                        instance,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior_to_current_point,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    )
                }
            }
            /// The FMI 3.0 modelDescription.xml of this binary, for the packager (see
            /// `fmuexport_model_description`). Not an FMI function.
            #[no_mangle]
            pub unsafe extern "C" fn fmuexport_model_description3(
                buf: *mut ::std::ffi::c_char,
                size: usize,
            ) -> usize {
                unsafe { ffi3::model_description_into::<M>(buf, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3Float32,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetFloat32", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3Int8,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetInt8", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3UInt8,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetUInt8", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3Int16,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetInt16", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3UInt16,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetUInt16", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3UInt32,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetUInt32", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *mut fmi3Int64,
                n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::get_int64::<M>(instance, value_references, n_value_references, values, n_values) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3UInt64,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetUInt64", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3String,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetString", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _value_sizes: *mut usize,
                _values: *mut fmi3Binary,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetBinary", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *mut fmi3Clock,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3GetClock", allowed::GET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3Float32,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetFloat32", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3Int8,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetInt8", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3UInt8,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetUInt8", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3Int16,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetInt16", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3UInt16,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetUInt16", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3UInt32,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetUInt32", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                values: *const fmi3Int64,
                n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::set_int64::<M>(instance, value_references, n_value_references, values, n_values) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3UInt64,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetUInt64", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3String,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetString", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _value_sizes: *const usize,
                _values: *const fmi3Binary,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetBinary", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                instance: fmi3Instance,
                value_references: *const fmi3ValueReference,
                n_value_references: usize,
                _values: *const fmi3Clock,
            ) -> fmi3Status {
                unsafe { ffi3::no_values::<M>(instance, "fmi3SetClock", allowed::SET, value_references, n_value_references) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                instance: fmi3Instance,
                _value_reference: fmi3ValueReference,
                _n_dependencies: *mut usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetNumberOfVariableDependencies", "not provided (providesPerElementDependencies=\"false\"; ModelStructure in the modelDescription says what depends on what)") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                instance: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element_indices_of_dependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _element_indices_of_independents: *mut usize,
                _dependency_kinds: *mut fmi3DependencyKind,
                _n_dependencies: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetVariableDependencies", "not provided (providesPerElementDependencies=\"false\"; ModelStructure in the modelDescription says what depends on what)") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                instance: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivatives=\"false\")") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                instance: fmi3Instance,
                _unknowns: *const fmi3ValueReference,
                _n_unknowns: usize,
                _knowns: *const fmi3ValueReference,
                _n_knowns: usize,
                _seed: *const fmi3Float64,
                _n_seed: usize,
                _sensitivity: *mut fmi3Float64,
                _n_sensitivity: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives=\"false\")") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(
                instance: fmi3Instance,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3EnterConfigurationMode", "this FMU has no structural parameters") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(
                instance: fmi3Instance,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3ExitConfigurationMode", "this FMU has no structural parameters") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetIntervalDecimal", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetIntervalFraction", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetShiftDecimal", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetShiftFraction", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetIntervalDecimal", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetIntervalFraction", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetShiftDecimal", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetShiftFraction", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
                instance: fmi3Instance,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3EvaluateDiscreteStates", "not provided (providesEvaluateDiscreteStates=\"false\")") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
                instance: fmi3Instance,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3EnterContinuousTimeMode", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                instance: fmi3Instance,
                _no_set_f_m_u_state_prior_to_current_point: fmi3Boolean,
                _enter_event_mode: *mut fmi3Boolean,
                _terminate_simulation: *mut fmi3Boolean,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3CompletedIntegratorStep", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(
                instance: fmi3Instance,
                _time: fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetTime", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                instance: fmi3Instance,
                _continuous_states: *const fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3SetContinuousStates", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                instance: fmi3Instance,
                _derivatives: *mut fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetContinuousStateDerivatives", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                instance: fmi3Instance,
                _event_indicators: *mut fmi3Float64,
                _n_event_indicators: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetEventIndicators", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                instance: fmi3Instance,
                _continuous_states: *mut fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetContinuousStates", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                instance: fmi3Instance,
                _nominals: *mut fmi3Float64,
                _n_continuous_states: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetNominalsOfContinuousStates", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                instance: fmi3Instance,
                _n_event_indicators: *mut usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetNumberOfEventIndicators", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                instance: fmi3Instance,
                _n_continuous_states: *mut usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetNumberOfContinuousStates", "this FMU does not implement Model Exchange") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                instance: fmi3Instance,
                _value_references: *const fmi3ValueReference,
                _n_value_references: usize,
                _orders: *const fmi3Int32,
                _values: *mut fmi3Float64,
                _n_values: usize,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3GetOutputDerivatives", "no output derivatives (maxOutputDerivativeOrder=\"0\")") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                instance: fmi3Instance,
                _clock_reference: fmi3ValueReference,
                _activation_time: fmi3Float64,
            ) -> fmi3Status {
                unsafe { ffi3::unsupported::<M>(instance, "fmi3ActivateModelPartition", "this FMU does not implement Scheduled Execution") }
            }
        };
    };
}
