# The controller's I/O as the driver's io_and_status_controller publishes it every control cycle.
Digital[] digital_in_states
Digital[] digital_out_states
Digital[] flag_states
Analog[] analog_in_states
Analog[] analog_out_states
