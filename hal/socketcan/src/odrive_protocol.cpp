// SPDX-License-Identifier: Apache-2.0
#include "vsa/can/odrive_codec.h"
#include "vsa/can/odrive_protocol.h"

namespace vsa::odrive {

const char* AxisStateName(std::uint8_t state) {
  switch (static_cast<AxisState>(state)) {
    case AxisState::kUndefined: return "UNDEFINED";
    case AxisState::kIdle: return "IDLE";
    case AxisState::kStartupSequence: return "STARTUP_SEQUENCE";
    case AxisState::kFullCalibrationSequence: return "FULL_CALIBRATION_SEQUENCE";
    case AxisState::kMotorCalibration: return "MOTOR_CALIBRATION";
    case AxisState::kSensorlessControl: return "SENSORLESS_CONTROL";
    case AxisState::kEncoderIndexSearch: return "ENCODER_INDEX_SEARCH";
    case AxisState::kEncoderOffsetCalibration: return "ENCODER_OFFSET_CALIBRATION";
    case AxisState::kClosedLoopControl: return "CLOSED_LOOP_CONTROL";
    case AxisState::kLockinSpin: return "LOCKIN_SPIN";
    case AxisState::kEncoderDirFind: return "ENCODER_DIR_FIND";
    case AxisState::kHoming: return "HOMING";
    case AxisState::kEncoderHallPolarityCalibration: return "ENCODER_HALL_POLARITY_CALIBRATION";
    case AxisState::kEncoderHallPhaseCalibration: return "ENCODER_HALL_PHASE_CALIBRATION";
    case AxisState::kAnticoggingCalibration: return "ANTICOGGING_CALIBRATION";
  }
  return "UNKNOWN_STATE";
}

const char* CmdName(std::uint8_t cmd) {
  switch (static_cast<Cmd>(cmd)) {
    case Cmd::kGetVersion: return "Get_Version";
    case Cmd::kHeartbeat: return "Heartbeat";
    case Cmd::kEstop: return "Estop";
    case Cmd::kGetError: return "Get_Error";
    case Cmd::kRxSdo: return "RxSdo";
    case Cmd::kTxSdo: return "TxSdo";
    case Cmd::kAddress: return "Address";
    case Cmd::kSetAxisState: return "Set_Axis_State";
    case Cmd::kGetEncoderEstimates: return "Get_Encoder_Estimates";
    case Cmd::kSetControllerMode: return "Set_Controller_Mode";
    case Cmd::kSetInputPos: return "Set_Input_Pos";
    case Cmd::kSetInputVel: return "Set_Input_Vel";
    case Cmd::kSetInputTorque: return "Set_Input_Torque";
    case Cmd::kSetLimits: return "Set_Limits";
    case Cmd::kGetIq: return "Get_Iq";
    case Cmd::kGetTemperature: return "Get_Temperature";
    case Cmd::kReboot: return "Reboot";
    case Cmd::kGetBusVoltageCurrent: return "Get_Bus_Voltage_Current";
    case Cmd::kClearErrors: return "Clear_Errors";
    case Cmd::kSetAbsolutePosition: return "Set_Absolute_Position";
    case Cmd::kSetPosGain: return "Set_Pos_Gain";
    case Cmd::kSetVelGains: return "Set_Vel_Gains";
    case Cmd::kGetTorques: return "Get_Torques";
    case Cmd::kGetPowers: return "Get_Powers";
    case Cmd::kEnterDfuMode: return "Enter_DFU_Mode";
  }
  return "UNKNOWN_CMD";
}

const char* FirstErrorName(std::uint32_t errors) {
  if (errors == 0) return "NONE";
  const std::uint32_t bit = errors & (~errors + 1u);
  switch (bit) {
    case kErrorInitializing: return "INITIALIZING";
    case kErrorSystemLevel: return "SYSTEM_LEVEL";
    case kErrorTimingError: return "TIMING_ERROR";
    case kErrorMissingEstimate: return "MISSING_ESTIMATE";
    case kErrorBadConfig: return "BAD_CONFIG";
    case kErrorDrvFault: return "DRV_FAULT";
    case kErrorMissingInput: return "MISSING_INPUT";
    case kErrorDcBusOverVoltage: return "DC_BUS_OVER_VOLTAGE";
    case kErrorDcBusUnderVoltage: return "DC_BUS_UNDER_VOLTAGE";
    case kErrorDcBusOverCurrent: return "DC_BUS_OVER_CURRENT";
    case kErrorDcBusOverRegenCurrent: return "DC_BUS_OVER_REGEN_CURRENT";
    case kErrorCurrentLimitViolation: return "CURRENT_LIMIT_VIOLATION";
    case kErrorMotorOverTemp: return "MOTOR_OVER_TEMP";
    case kErrorInverterOverTemp: return "INVERTER_OVER_TEMP";
    case kErrorVelocityLimitViolation: return "VELOCITY_LIMIT_VIOLATION";
    case kErrorPositionLimitViolation: return "POSITION_LIMIT_VIOLATION";
    case kErrorWatchdogTimerExpired: return "WATCHDOG_TIMER_EXPIRED";
    case kErrorEstopRequested: return "ESTOP_REQUESTED";
    case kErrorSpinoutDetected: return "SPINOUT_DETECTED";
    case kErrorBrakeResistorDisarmed: return "BRAKE_RESISTOR_DISARMED";
    case kErrorThermistorDisconnected: return "THERMISTOR_DISCONNECTED";
    case kErrorCalibrationError: return "CALIBRATION_ERROR";
    default: return "UNKNOWN";
  }
}

const char* DecodeStatusName(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kNotStandard: return "not a standard data frame";
    case DecodeStatus::kRemoteRequest: return "remote request";
    case DecodeStatus::kWrongCommand: return "wrong command id";
    case DecodeStatus::kWrongLength: return "wrong length";
  }
  return "?";
}

}  // namespace vsa::odrive
