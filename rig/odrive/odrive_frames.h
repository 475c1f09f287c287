/* The ODrive frames the plant emulates, one row per frame and firmware set. Written by
 * tools/make_dbc.py from rig/odrive/odrive_frames.py (its FRAMES, where each column is explained):
 * do not edit. odrive_can.c decides from it which frames a protocol has, which are requests,
 * which only an ODrive sends, and how short a command may be.
 *
 * X(cmd_id, versions, name, kind, min_dlc, answered, data_request) */
#ifndef WMR_RIG_ODRIVE_FRAMES_H
#define WMR_RIG_ODRIVE_FRAMES_H

/* versions: the firmware sets that have the frame */
enum { WMR_ODRV_IN_05 = 1, WMR_ODRV_IN_06 = 2 };
/* kind: COMMAND from the host; CYCLIC sent by the ODrive on its own; REQUEST answered with its own
   layout when asked by an RTR frame (or a data frame of DLC 0); CYCLIC_REQUEST both; ANSWER sent
   in answer to another frame */
enum {
  WMR_ODRV_KIND_COMMAND,
  WMR_ODRV_KIND_CYCLIC,
  WMR_ODRV_KIND_REQUEST,
  WMR_ODRV_KIND_CYCLIC_REQUEST,
  WMR_ODRV_KIND_ANSWER
};

#define WMR_ODRV_FRAMES(X) \
  X(0x00, WMR_ODRV_IN_06, "Get_Version", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                                    \
  X(0x01, WMR_ODRV_IN_05, "Heartbeat", WMR_ODRV_KIND_CYCLIC, 8, 0, 0)                                       \
  X(0x01, WMR_ODRV_IN_06, "Heartbeat", WMR_ODRV_KIND_CYCLIC, 8, 0, 0)                                       \
  X(0x02, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Estop", WMR_ODRV_KIND_COMMAND, 0, 0, 0)                         \
  X(0x03, WMR_ODRV_IN_05, "Get_Motor_Error", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                                \
  X(0x03, WMR_ODRV_IN_06, "Get_Error", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                                      \
  X(0x04, WMR_ODRV_IN_05, "Get_Encoder_Error", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                              \
  X(0x04, WMR_ODRV_IN_06, "RxSdo", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                                          \
  X(0x05, WMR_ODRV_IN_05, "Get_Sensorless_Error", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                           \
  X(0x05, WMR_ODRV_IN_06, "TxSdo", WMR_ODRV_KIND_ANSWER, 8, 0, 0)                                           \
  X(0x06, WMR_ODRV_IN_05, "Set_Axis_Node_ID", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                               \
  X(0x06, WMR_ODRV_IN_06, "Address", WMR_ODRV_KIND_COMMAND, 0, 1, 0)                                        \
  X(0x07, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Axis_State", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                \
  X(0x08, WMR_ODRV_IN_05, "Set_Axis_Startup_Config", WMR_ODRV_KIND_COMMAND, 0, 0, 0)                        \
  X(0x09, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Get_Encoder_Estimates", WMR_ODRV_KIND_CYCLIC_REQUEST, 8, 0, 0)  \
  X(0x0A, WMR_ODRV_IN_05, "Get_Encoder_Count", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                              \
  X(0x0B, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Controller_Mode", WMR_ODRV_KIND_COMMAND, 8, 0, 0)           \
  X(0x0C, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Input_Pos", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                 \
  X(0x0D, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Input_Vel", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                 \
  X(0x0E, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Input_Torque", WMR_ODRV_KIND_COMMAND, 4, 0, 0)              \
  X(0x0F, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Limits", WMR_ODRV_KIND_COMMAND, 8, 0, 0)                    \
  X(0x11, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Traj_Vel_Limit", WMR_ODRV_KIND_COMMAND, 4, 0, 0)            \
  X(0x12, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Traj_Accel_Limits", WMR_ODRV_KIND_COMMAND, 8, 0, 0)         \
  X(0x13, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Traj_Inertia", WMR_ODRV_KIND_COMMAND, 4, 0, 0)              \
  X(0x14, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Get_Iq", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                        \
  X(0x15, WMR_ODRV_IN_05, "Get_Sensorless_Estimates", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                       \
  X(0x15, WMR_ODRV_IN_06, "Get_Temperature", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                                \
  X(0x16, WMR_ODRV_IN_05, "Reboot", WMR_ODRV_KIND_COMMAND, 0, 0, 0)                                         \
  X(0x16, WMR_ODRV_IN_06, "Reboot", WMR_ODRV_KIND_COMMAND, 0, 0, 0)                                         \
  X(0x17, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Get_Bus_Voltage_Current", WMR_ODRV_KIND_REQUEST, 8, 0, 0)       \
  X(0x18, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Clear_Errors", WMR_ODRV_KIND_COMMAND, 0, 0, 0)                  \
  X(0x19, WMR_ODRV_IN_05, "Set_Linear_Count", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                               \
  X(0x19, WMR_ODRV_IN_06, "Set_Absolute_Position", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                          \
  X(0x1A, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Pos_Gain", WMR_ODRV_KIND_COMMAND, 4, 0, 0)                  \
  X(0x1B, WMR_ODRV_IN_05 | WMR_ODRV_IN_06, "Set_Vel_Gains", WMR_ODRV_KIND_COMMAND, 8, 0, 0)                 \
  X(0x1C, WMR_ODRV_IN_05, "Get_ADC_Voltage", WMR_ODRV_KIND_ANSWER, 8, 0, 0)                                 \
  X(0x1C, WMR_ODRV_IN_06, "Get_Torques", WMR_ODRV_KIND_REQUEST, 8, 0, 0)                                    \
  X(0x1D, WMR_ODRV_IN_05, "Get_Controller_Error", WMR_ODRV_KIND_REQUEST, 8, 0, 1)                           \
  X(0x1D, WMR_ODRV_IN_06, "Get_Powers", WMR_ODRV_KIND_REQUEST, 8, 0, 0)

#endif
