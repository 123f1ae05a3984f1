# One analog pin of the UR controller, in the domain it is configured for.
uint8 CURRENT=0
uint8 VOLTAGE=1

uint8 pin
uint8 domain
float32 state
