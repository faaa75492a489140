# Issue 40: the fault table of docs/control-and-bus.md, a test per row, one VM boot for them all
# (vcan_bus_faults, the fixture): winch-controller on vcan0, cdpr-drives on vcan1, cdpr-bus-faults
# between them (tools/vcan/bus-faults-test.py).
set(CDPR_BUS_FAULT_ROWS sync_drop_one sync_loss tpdo_drop targets_drop tpdo_delay_past_period sync_delay_past_3_periods
    duplicate_sync_rpdo reorder sync_jitter error_passive bus_off emcy reboot heartbeat_stop)
add_test(NAME vcan_bus_faults COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan/bus-faults.sh run ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
string(REPLACE ";" "," rows_csv "${CDPR_BUS_FAULT_ROWS}")
set_tests_properties(vcan_bus_faults PROPERTIES FIXTURES_SETUP bus_faults LABELS vcan TIMEOUT 900 RUN_SERIAL TRUE
                     ENVIRONMENT "CDPR_VM_KERNEL_CACHE=${CMAKE_BINARY_DIR}/vm-kernels;CDPR_BUS_FAULT_ROWS=${rows_csv}")
foreach(row IN LISTS CDPR_BUS_FAULT_ROWS)
  add_test(NAME vcan_bus_fault_${row} COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan/bus-faults.sh row ${CMAKE_BINARY_DIR} ${row})
  set_tests_properties(vcan_bus_fault_${row} PROPERTIES FIXTURES_REQUIRED bus_faults LABELS vcan)
endforeach()
