# One digital pin of the UR controller: the driver numbers digital_in_states 0-7 standard, 8-15 configurable,
# 16-17 the tool connector's inputs.
uint8 pin
bool state
