<?xml version="1.0" encoding="UTF-8"?>
<!--
  budvln DDS profiles (Fast DDS 2.9 XML). QoS of the five topics of
  docs/design.md "Transport"; tests/transport checks they agree with
  transport/topics.cc. Override: point FASTRTPS_DEFAULT_PROFILES_FILE (or the
  config key transport.profiles_file) at a file of your own; it replaces these
  built-in profiles (they are not merged), so start from a copy of this file:
  a profile it lacks is an error naming that profile.

  Participant profiles (config key transport.profile):
    budvln_participant           default transports (UDPv4 + SHM), multicast discovery
    budvln_participant_loopback  tests: UDPv4 on 127.0.0.1 only, unicast discovery
                                 through initial peer 127.0.0.1, no multicast.
                                 maxInitialPeersRange 60: Fast DDS numbers the
                                 participants of a process 0, 1, 2, ... for its
                                 whole life, and a peer only probes ids below the
                                 range (a benchmark process that had made ~30
                                 participants was no longer discovered). It must
                                 stay below 125: participant ports are domain*250
                                 + 2*id, so a larger range reaches the next
                                 domain's ports and two domains meet (measured)
  Topic profiles: budvln_<topic>_writer / budvln_<topic>_reader.

  Large samples: rollouts and weights use a bounded 1 MiB chunk type and
  data-sharing (AUTOMATIC: on when writer and reader share a host), so they
  never go through the 512 KiB SHM segment or 64 KB UDP fragments on one host.
  Data-sharing needs PREALLOCATED(_WITH_REALLOC) history memory.
  Depths are counted in chunks (1 MiB for rollouts and weights, 16 KiB for
  the others). Keep-all readers have histories far larger than any writer's
  window: a full keep-all reader history loses samples in Fast DDS 2.9, so
  back-pressure comes from credits on <topic>/flow (flow_control.h), which
  keep each writer at most topics.cc's depth messages ahead of each reader.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>budvln_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>60</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="budvln_participant">
      <rtps>
        <name>budvln</name>
      </rtps>
    </participant>

    <participant profile_name="budvln_participant_loopback">
      <rtps>
        <name>budvln</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>budvln_loopback_udp</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>

    <!-- tasks -->
    <data_writer profile_name="budvln_tasks_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod><nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_tasks_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>65536</max_samples><max_instances>1</max_instances><max_samples_per_instance>65536</max_samples_per_instance><allocated_samples>256</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- rollouts -->
    <data_writer profile_name="budvln_rollouts_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>16</max_samples><max_instances>1</max_instances><max_samples_per_instance>16</max_samples_per_instance><allocated_samples>16</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod><nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_rollouts_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>4096</max_samples><max_instances>1</max_instances><max_samples_per_instance>4096</max_samples_per_instance><allocated_samples>32</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- weights -->
    <data_writer profile_name="budvln_weights_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos><max_samples>32</max_samples><max_instances>1</max_instances><max_samples_per_instance>32</max_samples_per_instance><allocated_samples>32</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod><nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_weights_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos><max_samples>32</max_samples><max_instances>1</max_instances><max_samples_per_instance>32</max_samples_per_instance><allocated_samples>32</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- status -->
    <data_writer profile_name="budvln_status_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_status_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos><max_samples>64</max_samples><max_instances>1</max_instances><max_samples_per_instance>64</max_samples_per_instance><allocated_samples>64</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- control -->
    <data_writer profile_name="budvln_control_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>4</max_samples><max_instances>1</max_instances><max_samples_per_instance>4</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod><nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_control_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>4</max_samples><max_instances>1</max_instances><max_samples_per_instance>4</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- credits of keep-all topics (transport/internal/flow_control.h) -->
    <data_writer profile_name="budvln_flow_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="budvln_flow_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
